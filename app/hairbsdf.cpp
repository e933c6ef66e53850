// hairbsdf: the hair BSDF on its own, for look development and tests (interface.md, section 1).
//
//   hairbsdf eval   [options] < directions.csv
//   hairbsdf sample --theta-o T [--phi-o P] --count N [--seed S] [--sampling importance|uniform]
//   hairbsdf albedo --theta-o T [--phi-o P]
//   hairbsdf plot   --theta-o T [--phi-o P] -o FILE.png
//
// Exit status: 0 on success, 1 for bad input (the --surface list, a stdin line, a file that
// cannot be written), 2 for bad command-line use.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/command_line.h"
#include "app/hair_albedo.h"
#include "app/image_file.h"
#include "app/lobe_plot.h"
#include "hair/hair_bsdf.h"
#include "reyes/rib/diagnostics.h"
#include "reyes/rib/param_list.h"
#include "reyes/surface_parameters.h"
#include "shading/sampler.h"

namespace {

namespace rib = reyes::rib;
using app::OptionSpec;
using app::ParsedOptions;
using app::UsageError;
using hair::HairBsdf;
using hair::HairPoint;
using shading::BsdfSampling;
using shading::Color;
using shading::Vec3;

constexpr int kInputErrorStatus = 1;
// Beyond this many samples the CSV alone would be gigabytes: certainly a typo.
constexpr int64_t kMaxSampleCount = 10'000'000;
constexpr std::string_view kSurfaceSourceName = "<surface>";

// Input errors (in --surface or on stdin) are printed where they are found; this carries the
// exit status up to main().
struct ReportedInputError {};

// ---- the material: --surface and --strand ----------------------------------------------------

struct Material {
  hair::HairParameters params;
  Color cs{1, 1, 1};
  uint32_t strandId = 0;
};

const OptionSpec kSurfaceOption{"--surface", "", 1, "LIST",
                                "Surface \"hair\" parameters in RIB syntax, e.g.\n"
                                "'\"float betaR\" [5] \"color Ctrt\" [0.6 0.4 0.2]'.\n"
                                "Missing parameters take their defaults. \"color Cs\" [r g b]\n"
                                "in the list is the point's surface colour (default 1 1 1),\n"
                                "which Ctt and Ctrt default to"};
const OptionSpec kStrandOption{"--strand", "", 1, "N",
                               "strand id, which picks this strand's glint azimuth\n"
                               "within phiG +- phiGjitter (default 0)"};
const OptionSpec kSamplingOption{"--sampling", "", 1, "importance|uniform",
                                 "how directions are drawn, and so the pdf printed\n"
                                 "(default importance)"};
const OptionSpec kThetaOOption{"--theta-o", "", 1, "T",
                               "view inclination theta_o in degrees, in [-90, 90]"};
const OptionSpec kPhiOOption{"--phi-o", "", 1, "P",
                             "view azimuth phi_o in degrees, in [-180, 180] (default 0)"};
const OptionSpec kHelpOption{"--help", "-h", 0, "", "show this help"};

// "color Cs" is the surface colour of the point, not a parameter of the shader (in a scene it
// comes from Color or a primitive variable): take it out before binding the rest.
std::optional<Color> takeSurfaceColor(rib::ParamList& list, rib::ParamList& rest,
                                      rib::Diagnostics& diag) {
  std::optional<Color> cs;
  for (rib::Param& param : list) {
    if (param.name != "Cs") {
      rest.add(std::move(param));
    } else if (param.type != rib::ParamType::Color || param.arraySize != 1 ||
               param.floats.size() != 3) {
      diag.error(param.location, "Cs must be one colour: \"color Cs\" [r g b]");
    } else {
      cs = Color(param.floats[0], param.floats[1], param.floats[2]);
      if (cs->r < 0 || cs->g < 0 || cs->b < 0) {
        diag.warning(param.location, "Cs has negative components; clamped to 0");
        *cs = {std::max(cs->r, 0.0f), std::max(cs->g, 0.0f), std::max(cs->b, 0.0f)};
      }
    }
  }
  return cs;
}

// Parses and binds --surface; messages go to stderr as "<surface>:1:COL: error: ...".
Material materialFrom(const ParsedOptions& options) {
  Material material;
  material.strandId = static_cast<uint32_t>(options.integer("--strand", 0, 0, UINT32_MAX));

  rib::Diagnostics diag(&std::cerr);
  const std::string text = options.text("--surface", "");
  rib::ParamList list = rib::parseParameterList(text, kSurfaceSourceName, diag);
  rib::ParamList shaderParams;
  if (const std::optional<Color> cs = takeSurfaceColor(list, shaderParams, diag)) material.cs = *cs;

  auto file = std::make_shared<rib::SourceFile>();
  file->name = std::string(kSurfaceSourceName);
  const rib::SourceLocation wholeList{file, 1, 1};
  material.params = reyes::bindHairParameters(shaderParams, wholeList, diag);
  if (diag.errorCount() > 0) throw ReportedInputError{};
  return material;
}

BsdfSampling samplingFrom(const ParsedOptions& options) {
  return options.choice("--sampling", {"importance", "uniform"}, "importance") == "uniform"
             ? BsdfSampling::Uniform
             : BsdfSampling::Importance;
}

// ---- angles ----------------------------------------------------------------------------------

// Why an inclination or azimuth (degrees) is out of range, or an empty string.
std::string angleRangeError(std::string_view name, double degrees, double limit) {
  if (degrees >= -limit && degrees <= limit) return {};
  char text[160];
  std::snprintf(text, sizeof text, "%s = %.9g is outside [%g, %g] degrees",
                std::string(name).c_str(), degrees, -limit, limit);
  return text;
}
constexpr double kThetaLimit = 90, kPhiLimit = 180;

double angleOption(const ParsedOptions& options, std::string_view option, std::string_view name,
                   double limit, std::optional<double> fallback) {
  const double degrees =
      fallback ? options.number(option, *fallback) : options.requiredNumber(option);
  if (std::string why = angleRangeError(name, degrees, limit); !why.empty())
    throw UsageError("option " + std::string(option) + ": " + why);
  return degrees;
}

Vec3 direction(double thetaDegrees, double phiDegrees) {
  return hair::fibreDirection(shading::radians(float(thetaDegrees)),
                              shading::radians(float(phiDegrees)));
}

struct View {
  double thetaO, phiO;
};

View viewFrom(const ParsedOptions& options) {
  return {angleOption(options, "--theta-o", "theta_o", kThetaLimit, std::nullopt),
          angleOption(options, "--phi-o", "phi_o", kPhiLimit, 0.0)};
}

// ---- output ----------------------------------------------------------------------------------

// Nine significant digits: every float prints distinctly and reads back exactly.
void printColor(Color c) {
  std::printf("%.9g,%.9g,%.9g", c.r, c.g, c.b);
}

// ---- eval ------------------------------------------------------------------------------------

// One line of eval's input: theta_o,phi_o,theta_i,phi_i in degrees.
struct DirectionPair {
  double thetaO, phiO, thetaI, phiI;
};

std::string_view trimmed(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && space(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && space(s.back()))
    s.remove_suffix(1);
  return s;
}

// Parses a line, or returns why it is malformed.
std::optional<DirectionPair> parseDirectionPair(std::string_view line, std::string& error) {
  static constexpr std::string_view kColumns[4] = {"theta_o", "phi_o", "theta_i", "phi_i"};
  double values[4];
  int column = 0;
  for (size_t start = 0;; ++column) {
    const size_t comma = line.find(',', start);
    const std::string_view field =
        trimmed(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (column < 4) {
      std::string why;
      const std::optional<double> v = app::parseFiniteNumber(field, why);
      if (!v) {
        error = std::string(kColumns[column]) + ": " + why;
        return std::nullopt;
      }
      values[column] = *v;
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (column != 3) {
    error = "expected 4 comma-separated values theta_o,phi_o,theta_i,phi_i, got " +
            std::to_string(column + 1);
    return std::nullopt;
  }
  for (int k = 0; k < 4; ++k) {
    error = angleRangeError(kColumns[k], values[k], k % 2 == 0 ? kThetaLimit : kPhiLimit);
    if (!error.empty()) return std::nullopt;
  }
  return DirectionPair{values[0], values[1], values[2], values[3]};
}

// Stops at the first malformed line: the lines before it have been answered, and the error
// names the line, so that a script sees exactly how far it got.
int runEval(const ParsedOptions& options) {
  const BsdfSampling sampling = samplingFrom(options);
  const Material material = materialFrom(options);
  const HairBsdf bsdf(material.params, sampling);

  std::printf("f_r,f_g,f_b,pdf\n");
  std::optional<View> preparedView;
  HairPoint point;
  std::string line;
  bool sawData = false;
  for (int lineNumber = 1; std::getline(std::cin, line); ++lineNumber) {
    const std::string_view text = trimmed(line);
    if (text.empty() || text.starts_with('#')) continue;
    // A CSV file with its header line may be piped in as it is.
    if (!sawData && text == "theta_o,phi_o,theta_i,phi_i") continue;
    sawData = true;
    std::string error;
    const std::optional<DirectionPair> d = parseDirectionPair(text, error);
    if (!d) {
      std::fflush(stdout);
      std::fprintf(stderr, "stdin:%d: error: %s\n", lineNumber, error.c_str());
      throw ReportedInputError{};
    }
    // Consecutive lines with the same view share the point's constants, as in a renderer.
    if (!preparedView || preparedView->thetaO != d->thetaO || preparedView->phiO != d->phiO) {
      point = bsdf.prepare(direction(d->thetaO, d->phiO), material.cs, material.strandId);
      preparedView = View{d->thetaO, d->phiO};
    }
    const shading::BsdfValue v = bsdf.eval(point, direction(d->thetaI, d->phiI));
    printColor(v.f);
    std::printf(",%.9g\n", v.pdf);
  }
  return 0;
}

// ---- sample ----------------------------------------------------------------------------------

double degreesOf(double radians) {
  return radians * (180 / std::numbers::pi);
}

int runSample(const ParsedOptions& options) {
  const View view = viewFrom(options);
  const int64_t count = options.requiredInteger("--count", 1, kMaxSampleCount);
  const auto seed = static_cast<uint64_t>(options.integer("--seed", 0, 0, INT64_MAX));
  const BsdfSampling sampling = samplingFrom(options);
  const Material material = materialFrom(options);
  const HairBsdf bsdf(material.params, sampling);
  const HairPoint point =
      bsdf.prepare(direction(view.thetaO, view.phiO), material.cs, material.strandId);

  shading::IndependentSampler sampler(seed);
  std::printf("theta_i,phi_i,f_r,f_g,f_b,pdf,weight_r,weight_g,weight_b,lobe\n");
  for (int64_t k = 0; k < count; ++k) {
    sampler.startSample(0, static_cast<uint32_t>(k));
    const float uLobe = sampler.get1D();
    const hair::HairBsdfSample s = bsdf.sample(point, uLobe, sampler.get2D());
    // theta from atan2, not asin: near the poles asin(x) loses all precision.
    const double thetaI = degreesOf(std::atan2(double(s.wi.x), std::hypot(s.wi.y, s.wi.z)));
    const double phiI = degreesOf(std::atan2(double(s.wi.z), double(s.wi.y)));
    std::printf("%.9g,%.9g,", thetaI, phiI);
    printColor(s.f);
    std::printf(",%.9g,", s.pdf);
    printColor(s.weight);
    std::printf(",%s\n", hair::lobeName(s.lobe));
  }
  return 0;
}

// ---- albedo ----------------------------------------------------------------------------------

int runAlbedo(const ParsedOptions& options) {
  const View view = viewFrom(options);
  const Material material = materialFrom(options);
  const HairBsdf bsdf(material.params);
  const HairPoint point =
      bsdf.prepare(direction(view.thetaO, view.phiO), material.cs, material.strandId);
  std::printf("rho_r,rho_g,rho_b\n");
  printColor(app::directionalAlbedo(bsdf, point));
  std::printf("\n");
  return 0;
}

// ---- plot ------------------------------------------------------------------------------------

int runPlot(const ParsedOptions& options) {
  const View view = viewFrom(options);
  const std::string output = options.requiredText("--output");
  app::LobePlotSettings settings;
  settings.fontPath = options.text("--font", app::kChartFont);
  const Material material = materialFrom(options);

  if (!std::filesystem::is_regular_file(settings.fontPath)) {
    std::fprintf(stderr,
                 "hairbsdf plot: warning: font '%s' not found (Debian package "
                 "fonts-dejavu-core); drawing the chart without labels\n",
                 settings.fontPath.c_str());
  }
  settings.thetaO = float(view.thetaO);
  settings.phiO = float(view.phiO);
  settings.cs = material.cs;
  settings.strandId = material.strandId;
  const OIIO::ImageBuf chart = app::drawLobePlot(HairBsdf(material.params), settings);
  if (std::string why = app::writeImageAtomically(chart, output, OIIO::TypeDesc::UINT8);
      !why.empty()) {
    std::fprintf(stderr, "hairbsdf plot: error: %s\n", why.c_str());
    return kInputErrorStatus;
  }
  return 0;
}

// ---- commands --------------------------------------------------------------------------------

struct Command {
  std::string_view name;
  std::string_view synopsis;
  std::string_view description;
  std::vector<OptionSpec> options;
  int (*run)(const ParsedOptions&);
};

const std::vector<Command>& commands() {
  static const std::vector<Command> list{
      {"eval",
       "eval [--surface LIST] [--strand N] [--sampling MODE] < directions.csv",
       "Reads lines theta_o,phi_o,theta_i,phi_i (degrees, fibre frame; an optional header line\n"
       "with these names, blank lines and '#' comments are skipped) and prints f_r,f_g,f_b,pdf\n"
       "for each: the BSDF without the cosine, and the solid-angle density (1/sr) with which\n"
       "'sample' draws theta_i,phi_i. Stops at the first malformed line with\n"
       "'stdin:LINE: error: ...' and exit status 1; the lines before it have been answered.",
       {kSurfaceOption, kStrandOption, kSamplingOption, kHelpOption},
       runEval},
      {"sample",
       "sample --theta-o T [--phi-o P] --count N [--seed S] [--sampling MODE] [--surface LIST]",
       "Draws N incident directions for the view (theta_o, phi_o) and prints\n"
       "theta_i,phi_i,f_r,f_g,f_b,pdf,weight_r,weight_g,weight_b,lobe per sample, where\n"
       "weight = f cos(theta_i) / pdf and lobe is R, TT, TRT, G, D or U (uniform sampling).\n"
       "Sample k uses the k-th numbers of an independent PCG32 sampler with the given seed.",
       {kThetaOOption,
        kPhiOOption,
        {"--count", "", 1, "N", "number of samples, 1 to 10000000"},
        {"--seed", "", 1, "S", "random seed, a non-negative integer (default 0)"},
        kSamplingOption,
        kSurfaceOption,
        kStrandOption,
        kHelpOption},
       runSample},
      {"albedo",
       "albedo --theta-o T [--phi-o P] [--surface LIST] [--strand N]",
       "Prints the directional albedo rho_r,rho_g,rho_b = integral of S cos(theta_i) dw_i over\n"
       "the sphere, by composite Gauss-Legendre quadrature (about 1e-6 relative accuracy).\n"
       "The model is not energy conserving: values above 1 are expected.",
       {kThetaOOption, kPhiOOption, kSurfaceOption, kStrandOption, kHelpOption},
       runAlbedo},
      {"plot",
       "plot --theta-o T [--phi-o P] -o FILE.png [--surface LIST] [--strand N]",
       "Draws the lobes at the view: (a) against theta_i, each lobe at its peak azimuth;\n"
       "(b) against the relative azimuth on the specular cone theta_i = -theta_o. Log scale,\n"
       "luminance of S. The image is written to a temporary file and renamed into place.",
       {kThetaOOption,
        kPhiOOption,
        {"--output", "-o", 1, "FILE", "image to write (.png, or any format OpenImageIO writes)"},
        {"--font", "", 1, "FILE", "TrueType font for the labels (default DejaVu Sans)"},
        kSurfaceOption,
        kStrandOption,
        kHelpOption},
       runPlot},
  };
  return list;
}

void printCommandHelp(const Command& c) {
  std::printf("usage: hairbsdf %s\n\n%s\n\noptions:\n%s", std::string(c.synopsis).c_str(),
              std::string(c.description).c_str(), app::formatOptionHelp(c.options).c_str());
  std::printf(
      "\nAngles are degrees in the fibre frame: theta is the angle from the plane normal to the\n"
      "fibre (positive toward the tip), phi the azimuth around it. Exit status: 0 success,\n"
      "1 bad --surface or input, 2 bad command-line use.\n");
}

void printOverview(std::FILE* out) {
  std::fprintf(out,
               "usage: hairbsdf COMMAND [options]\n\n"
               "The hair BSDF of Surface \"hair\" on its own, for look development and tests.\n\n"
               "commands:\n");
  for (const Command& c : commands())
    std::fprintf(out, "  %s\n", std::string(c.synopsis).c_str());
  std::fprintf(out, "\nRun 'hairbsdf COMMAND --help' for a command's options.\n");
}

int runCommand(const Command& command, const std::vector<std::string>& args) {
  try {
    const ParsedOptions options = app::parseOptions(args, command.options);
    if (options.has("--help")) {
      printCommandHelp(command);
      return 0;
    }
    if (!options.positional().empty())
      throw UsageError("unexpected argument '" + options.positional().front() + "'");
    return command.run(options);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "hairbsdf %s: %s\nRun 'hairbsdf %s --help' for usage.\n",
                 std::string(command.name).c_str(), e.what(), std::string(command.name).c_str());
    return app::kUsageExitStatus;
  }
}

int run(const std::vector<std::string>& args) {
  if (args.empty()) {
    printOverview(stderr);
    return app::kUsageExitStatus;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    printOverview(stdout);
    return 0;
  }
  for (const Command& c : commands())
    if (args[0] == c.name) return runCommand(c, {args.begin() + 1, args.end()});
  std::fprintf(stderr, "hairbsdf: unknown command '%s'\n", args[0].c_str());
  printOverview(stderr);
  return app::kUsageExitStatus;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run({argv + 1, argv + argc});
  } catch (const ReportedInputError&) {
    return kInputErrorStatus;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hairbsdf: error: %s\n", e.what());
    return kInputErrorStatus;
  }
}
