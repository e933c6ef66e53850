// Wall-clock seconds for the per-stage timings that statistics report.
#pragma once

#include <chrono>

namespace shading {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace shading
