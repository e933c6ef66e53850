// hairgen: procedural hair as RIB, a whole scene or an archive for ReadArchive.
//   hairgen --style scalp --strands 5000 --seed 3 -o scalp.rib
// Exit status: 0 on success, 1 if the file could not be written, 2 for bad command-line use.
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "app/command_line.h"
#include "app/hair_generator.h"
#include "reyes/atomic_file.h"

namespace {

using app::HairParams;
using app::HairStyle;

constexpr auto kOptions = std::to_array<app::OptionSpec>({
    {"--style", "", 1, "ball|scalp", "a hair ball, or hair hanging from a head (default ball)"},
    {"--strands", "", 1, "N", "number of strands"},
    {"--segments", "", 1, "S", "cubic segments per strand (default 16)"},
    {"--seed", "", 1, "N", "random seed (default 0); the same seed gives the same file"},
    {"--length", "", 1, "L", "strand length along its centre line, +-20% per strand"},
    {"--radius", "", 1, "R", "radius of the sphere the strands are rooted on (default 1)"},
    {"--root-width", "", 1, "W", "strand diameter at the root"},
    {"--tip-width", "", 1, "W", "strand diameter at the tip (at most the root width)"},
    {"--curl-radius", "", 1, "R", "radius of the helix the strand coils in (0: no curl)"},
    {"--curl-frequency", "", 1, "F", "helix turns per unit of strand length"},
    {"--gravity", "", 1, "G",
     "droop toward -y: radians per strand length the limp tip turns\n"
     "(the root is stiff)"},
    {"--bend", "", 1, "DEG", "random bend of each centre line, 30-100% of DEG degrees"},
    {"--color", "", 3, "R G B", "base colour in [0, 1]; each strand's Cs varies around it"},
    {"--archive", "", 0, "", "write only the hair (an attribute block) for ReadArchive"},
    {"--no-sphere", "", 0, "", "leave the sphere out of the scene"},
    {"--output", "-o", 1, "FILE", "RIB file to write (default: standard output)"},
    {"--help", "-h", 0, "", "show this help"},
});

// The defaults of each style, from the generator itself so that the help cannot go stale.
void printStyleDefaults(std::ostream& out) {
  const HairParams ball = HairParams::defaultsFor(HairStyle::Ball);
  const HairParams scalp = HairParams::defaultsFor(HairStyle::Scalp);
  const auto row = [&](const char* option, double ballValue, double scalpValue) {
    out << "  " << std::left << std::setw(18) << option << std::setw(8) << ballValue << scalpValue
        << "\n";
  };
  out << "\ndefaults            ball    scalp\n";
  row("--strands", ball.strands, scalp.strands);
  row("--length", ball.length, scalp.length);
  row("--root-width", ball.rootWidth, scalp.rootWidth);
  row("--tip-width", ball.tipWidth, scalp.tipWidth);
  row("--curl-radius", ball.curlRadius, scalp.curlRadius);
  row("--curl-frequency", ball.curlFrequency, scalp.curlFrequency);
  row("--gravity", ball.gravity, scalp.gravity);
  row("--bend", ball.bendDegrees, scalp.bendDegrees);
  out << "  --color           " << ball.color.r << " " << ball.color.g << " " << ball.color.b
      << " (ball), " << scalp.color.r << " " << scalp.color.g << " " << scalp.color.b
      << " (scalp)\n";
}

void printUsage(std::ostream& out) {
  out << "usage: hairgen [options] [-o FILE.rib]\n"
         "Generates hair as one RIB Curves call (cubic b-spline), in a complete scene with a\n"
         "camera, lights and a Surface \"hair\", or with --archive alone.\n\n"
      << app::formatOptionHelp(kOptions);
  printStyleDefaults(out);
}

float number(const app::ParsedOptions& options, std::string_view name, float fallback) {
  return static_cast<float>(options.number(name, fallback));
}

HairParams paramsFrom(const app::ParsedOptions& options) {
  const std::string style = options.choice("--style", {"ball", "scalp"}, "ball");
  HairParams p = HairParams::defaultsFor(style == "scalp" ? HairStyle::Scalp : HairStyle::Ball);
  p.strands = static_cast<int>(options.integer("--strands", p.strands, 1, 10'000'000));
  p.segments = static_cast<int>(options.integer("--segments", p.segments, 1, 1000));
  p.seed =
      static_cast<uint64_t>(options.integer("--seed", 0, 0, std::numeric_limits<int64_t>::max()));
  p.length = number(options, "--length", p.length);
  p.radius = number(options, "--radius", p.radius);
  p.rootWidth = number(options, "--root-width", p.rootWidth);
  p.tipWidth = number(options, "--tip-width", p.tipWidth);
  p.curlRadius = number(options, "--curl-radius", p.curlRadius);
  p.curlFrequency = number(options, "--curl-frequency", p.curlFrequency);
  p.gravity = number(options, "--gravity", p.gravity);
  p.bendDegrees = number(options, "--bend", p.bendDegrees);
  if (options.has("--color")) {
    std::array<float, 3> rgb{};
    std::string error;
    for (size_t i = 0; i < 3; ++i) {
      const auto value = app::parseFiniteNumber(options.values("--color")[i], error);
      if (!value) throw app::UsageError("option --color: " + error);
      rgb[i] = static_cast<float>(*value);
    }
    p.color = {rgb[0], rgb[1], rgb[2]};
  }
  if (const std::string problem = app::validateHairParams(p); !problem.empty())
    throw app::UsageError(problem);
  return p;
}

// Coarsely sampled curls turn into polygons; worth saying, not worth refusing.
void warnIfCurlsUndersampled(const HairParams& p) {
  const float turns = p.curlFrequency * p.length;
  constexpr float kMinSegmentsPerTurn = 6;
  if (p.curlRadius > 0 && static_cast<float>(p.segments) < kMinSegmentsPerTurn * turns) {
    std::cerr << "hairgen: warning: about " << p.segments / turns
              << " segments per curl turn; curls will look angular (raise --segments)\n";
  }
}

// "dir/hairball.rib" renders to "hairball.exr".
std::string displayNameFor(const std::string& outputPath) {
  if (outputPath.empty()) return "hair.exr";
  return std::filesystem::path(outputPath).stem().string() + ".exr";
}

// Writes beside `path` and renames into place, so that a failed run never leaves a truncated
// scene. Returns an empty string or why it failed.
std::string writeAtomically(const std::string& path, const HairParams& params,
                            const app::RibSceneOptions& scene) {
  return reyes::writeFileAtomically(path, [&](const std::string& temporary) -> std::string {
    errno = 0;
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    bool written = file && app::writeHairRib(file, params, scene);
    file.close();
    if (written && !file.fail()) return {};
    return errno != 0 ? std::strerror(errno) : "write failed";
  });
}

int run(const std::vector<std::string>& args) {
  const app::ParsedOptions options = app::parseOptions(args, kOptions);
  if (options.has("--help")) {
    printUsage(std::cout);
    return 0;
  }
  if (!options.positional().empty())
    throw app::UsageError("unexpected argument '" + options.positional().front() + "'");

  const HairParams params = paramsFrom(options);
  warnIfCurlsUndersampled(params);
  const std::string output = options.text("--output", "-");
  app::RibSceneOptions scene;
  scene.archive = options.has("--archive");
  scene.includeSphere = !options.has("--no-sphere");
  scene.displayName = displayNameFor(output == "-" ? "" : output);

  if (output == "-") {
    std::ios::sync_with_stdio(false);
    if (app::writeHairRib(std::cout, params, scene)) return 0;
    std::cerr << "hairgen: error: cannot write to standard output\n";
    return 1;
  }
  if (const std::string error = writeAtomically(output, params, scene); !error.empty()) {
    std::cerr << "hairgen: error: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const app::UsageError& e) {
    std::cerr << "hairgen: error: " << e.what() << "\n"
              << "run 'hairgen --help' for usage\n";
    return app::kUsageExitStatus;
  }
}
