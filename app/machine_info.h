// One line describing the machine a benchmark ran on, for the figures it prints.
#pragma once

#include <fstream>
#include <string>
#include <thread>

namespace app {

inline std::string machineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) +
         " hardware threads, compiler " + __VERSION__;
}

}  // namespace app
