// REYES scaling benchmark: renders hairgen scalp scenes of increasing strand counts at two
// resolutions with the render binary (a subprocess, so that each run's peak RSS is its own) and
// prints one table of counts, times and memory from render's --stats JSON.
//   bench_reyes [--threads N] [--strands 10000,50000,150000] [--keep DIR]
// Shows that time grows about linearly with the strand count and that peak memory is bounded by
// the buckets, far below what the whole diced scene would need.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/machine_info.h"
#include "reyes/grid.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

constexpr int kSegments = 16;
constexpr int kSeed = 7;

struct Resolution {
  int width, height;
};
constexpr Resolution kResolutions[] = {{1280, 720}, {640, 360}};

// Bytes one shading point of a CurveStrip grid holds in reyes::ShadingGrid: the input arrays
// P, T, side, width, Cs, Os, strandId, the outputs Ci, Oi, and two raster vertices.
constexpr size_t kBytesPerStripPoint = 3 * sizeof(shading::Vec3) + sizeof(float) +
                                       2 * sizeof(shading::Color) + sizeof(uint32_t) +
                                       2 * sizeof(shading::Color) + 2 * sizeof(reyes::RasterVertex);

struct Run {
  int strands = 0;
  Resolution resolution{};
  std::map<std::string, double> stats;
  double loadPeakBytes = 0;  // peak of a run that renders one bucket: libraries + the scene
  double get(const std::string& key) const {
    const auto it = stats.find(key);
    return it == stats.end() ? -1 : it->second;
  }
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "bench_reyes: %s\n", message.c_str());
  std::exit(1);
}

// Runs argv[0] with the arguments, waits, and fails unless it exits with status 0.
void runProgram(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
    fail("cannot start " + args[0]);
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string command;
    for (const std::string& a : args)
      command += (command.empty() ? "" : " ") + a;
    fail("command failed: " + command);
  }
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every "key": number pair in the JSON, nesting ignored (render's keys are all distinct).
std::map<std::string, double> parseFlatNumbers(const std::string& json) {
  std::map<std::string, double> out;
  for (size_t pos = 0; (pos = json.find('"', pos)) != std::string::npos;) {
    const size_t end = json.find('"', pos + 1);
    if (end == std::string::npos) break;
    const std::string key = json.substr(pos + 1, end - pos - 1);
    size_t v = json.find_first_not_of(" \t\n", end + 1);
    pos = end + 1;
    if (v == std::string::npos || json[v] != ':') continue;
    v = json.find_first_not_of(" \t\n", v + 1);
    if (v == std::string::npos) break;
    char* stop = nullptr;
    const double value = std::strtod(json.c_str() + v, &stop);
    if (stop != json.c_str() + v) out[key] = value;
  }
  return out;
}

// The scene with its Format line replaced by the given resolution.
void writeWithFormat(const fs::path& from, const fs::path& to, Resolution r) {
  std::istringstream in(readFile(from));
  std::ofstream out(to, std::ios::binary);
  bool replaced = false;
  for (std::string line; std::getline(in, line);) {
    if (!replaced && line.rfind("Format ", 0) == 0) {
      line = "Format " + std::to_string(r.width) + " " + std::to_string(r.height) + " 1";
      replaced = true;
    }
    out << line << '\n';
  }
  if (!replaced) fail("no Format line in " + from.string());
  if (!out.flush()) fail("cannot write " + to.string());
}

std::vector<int> parseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const long n = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || n <= 0) fail("bad --strands list: " + text);
    out.push_back(static_cast<int>(n));
  }
  if (out.empty()) fail("empty --strands list");
  return out;
}

std::string resolutionText(Resolution r) {
  return std::to_string(r.width) + "x" + std::to_string(r.height);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> strandCounts = {10000, 50000, 150000};
  std::string threads;
  std::string keepDir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--threads" || a == "--strands" || a == "--keep") && i + 1 < argc) {
      const std::string value = argv[++i];
      if (a == "--threads")
        threads = value;
      else if (a == "--strands")
        strandCounts = parseList(value);
      else
        keepDir = value;
    } else {
      std::fprintf(stderr, "usage: bench_reyes [--threads N] [--strands N,N,...] [--keep DIR]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }

  const fs::path binDir = fs::read_symlink("/proc/self/exe").parent_path();
  const std::string render = (binDir / "render").string();
  const std::string hairgen = (binDir / "hairgen").string();
  for (const std::string& p : {render, hairgen})
    if (access(p.c_str(), X_OK) != 0) fail("not found: " + p + " (build render and hairgen)");

  fs::path dir;
  if (!keepDir.empty()) {
    dir = keepDir;
    fs::create_directories(dir);
  } else {
    std::string pattern = (fs::temp_directory_path() / "bench_reyes.XXXXXX").string();
    if (!mkdtemp(pattern.data())) fail("cannot create a temporary directory");
    dir = pattern;
  }

  std::printf("REYES scaling benchmark: hairgen scalp, %d segments, seed %d\n", kSegments, kSeed);
  std::printf("machine: %s\n", app::machineDescription().c_str());
  std::printf(
      "threads: %s\n\n",
      threads.empty()
          ? ("all cores (" + std::to_string(std::thread::hardware_concurrency()) + ")").c_str()
          : threads.c_str());
  std::fflush(stdout);

  std::vector<Run> runs;
  for (const int strands : strandCounts) {
    const std::string base = "scalp_" + std::to_string(strands);
    const fs::path full = dir / (base + ".rib");
    std::fprintf(stderr, "generating %d strands ...\n", strands);
    runProgram({hairgen, "--style", "scalp", "--strands", std::to_string(strands), "--segments",
                std::to_string(kSegments), "--seed", std::to_string(kSeed), "-o", full.string()});
    for (const Resolution r : kResolutions) {
      const std::string tag = base + "_" + resolutionText(r);
      fs::path scene = full;
      if (r.width != kResolutions[0].width || r.height != kResolutions[0].height) {
        scene = dir / (tag + ".rib");
        writeWithFormat(full, scene, r);
      }
      const fs::path stats = dir / (tag + ".json");
      std::vector<std::string> args = {
          render, "-q", "-o", (dir / (tag + ".exr")).string(), "--stats", stats.string()};
      if (!threads.empty()) args.insert(args.end(), {"--threads", threads});
      args.push_back(scene.string());
      std::fprintf(stderr, "rendering %d strands at %s ...\n", strands, resolutionText(r).c_str());
      runProgram(args);
      Run run{strands, r, parseFlatNumbers(readFile(stats))};
      // The same scene cropped to one bucket: what loading costs, so that the rest of the peak
      // is what rendering holds (diced grids, buckets).
      std::vector<std::string> loadArgs = args;
      loadArgs.insert(loadArgs.end() - 1, {"--crop", "0", "0.001", "0", "0.001"});
      runProgram(loadArgs);
      run.loadPeakBytes = parseFlatNumbers(readFile(stats))["peak_rss_bytes"];
      runs.push_back(std::move(run));
    }
  }

  std::printf("%8s %9s %7s %10s %10s %10s %8s %7s %7s %7s %7s %7s %7s %8s %8s %9s %10s\n",
              "strands", "res", "grids", "micropolys", "mp visits", "shade pts", "wall s", "parse",
              "dice", "shade", "hide", "filter", "write", "peak MB", "load MB", "render MB",
              "diced MB");
  for (const Run& run : runs) {
    const double micropolygons = run.get("micropolygons");
    std::printf(
        "%8d %9s %7.0f %10.0f %10.0f %10.0f %8.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f "
        "%8.1f %8.1f %9.1f %10.1f\n",
        run.strands, resolutionText(run.resolution).c_str(), run.get("grids"), micropolygons,
        run.get("micropolygon_bucket_visits"), run.get("shading_points"), run.get("wall_seconds"),
        run.get("parse"), run.get("dice"), run.get("shade"), run.get("hide"), run.get("filter"),
        run.get("write"), run.get("peak_rss_bytes") / 1e6, run.loadPeakBytes / 1e6,
        (run.get("peak_rss_bytes") - run.loadPeakBytes) / 1e6,
        micropolygons * kBytesPerStripPoint / 1e6);
  }
  std::printf(
      "\ndice/shade/hide/filter are summed over threads. load MB: peak of the same render "
      "cropped to one bucket (shared libraries, about 135 MB, and the parsed scene);\n"
      "render MB = peak - load: what rendering holds. diced MB = micropolygons x %zu "
      "bytes per CurveStrip shading point (reyes/grid.h): the whole diced scene at once\n",
      kBytesPerStripPoint);

  const auto find = [&](int strands, Resolution r) -> const Run* {
    for (const Run& run : runs)
      if (run.strands == strands && run.resolution.width == r.width) return &run;
    return nullptr;
  };
  if (strandCounts.size() >= 2) {
    const int big = strandCounts.back(), small = strandCounts[strandCounts.size() - 2];
    for (const Resolution r : kResolutions) {
      const Run* a = find(big, r);
      const Run* b = find(small, r);
      const double ratio = a->get("wall_seconds") / b->get("wall_seconds");
      std::printf("time(%d)/time(%d) at %s: %.2f (strands x%.2f)", big, small,
                  resolutionText(r).c_str(), ratio, double(big) / small);
      if (big == 150000 && small == 50000)
        std::printf("  acceptance <= 3.5: %s", ratio <= 3.5 ? "PASS" : "FAIL");
      std::printf("\n");
    }
  }
  for (const int strands : strandCounts) {
    const Run* a = find(strands, kResolutions[0]);
    const Run* b = find(strands, kResolutions[1]);
    const auto rendering = [](const Run* r) {
      return (r->get("peak_rss_bytes") - r->loadPeakBytes) / 1e6;
    };
    std::printf("render memory %d strands: %s %.1f MB, %s %.1f MB (whole diced scene %.0f MB)\n",
                strands, resolutionText(kResolutions[0]).c_str(), rendering(a),
                resolutionText(kResolutions[1]).c_str(), rendering(b),
                a->get("micropolygons") * kBytesPerStripPoint / 1e6);
  }

  if (keepDir.empty())
    fs::remove_all(dir);
  else
    std::printf("\nscenes, images and stats kept in %s\n", dir.c_str());
  return 0;
}
