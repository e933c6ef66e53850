// Variance-reduction benchmark (testing.md, "Variance reduction, honestly"): the scenes of
// app/examples/lighting rendered with ISHair importance sampling and with the uniform-sphere
// baseline at equal sample counts, against references rendered with the other strategy.
//   bench_lighting [--quick] [--setups a,b] [--out DIR] [--seeds K] [--samples N]
//                  [--strategy mis|light|bsdf] [--pixel-samples P] [--scenes DIR]
//                  [--no-yardstick] [--yardstick-seeds K]
//
// Per setup it renders, in process (loadScene with OptionOverrides, then render), so that the
// times are render times only:
//  - two references at 64x the samples (16x with indirect lighting, for time), one per BSDF
//    sampling, each with the "mis" strategy; ISHair is measured against the uniform reference
//    and uniform against the ISHair one, so that a bias of either sampler shows as an error
//    instead of cancelling;
//  - over K seeds: ISHair and uniform at N and at 4N samples, with "mis" and with "bsdf" (BSDF
//    sampling alone) for direct lighting, and "bsdf" (at the shading points and at every path
//    vertex) for the setups with indirect lighting, as the issue asks. --strategy picks one
//    strategy for every setup (mis: the other reading of the seed material for indirect
//    lighting, MIS at every vertex, paths drawn by the BSDF sampler);
//  - the same at N with the yardstick of shading/tabulated_bsdf.h, which samples the hair at
//    every shading point and path vertex in proportion to a table of its f cos (matte surfaces
//    by the cosine, exactly so): how far any sampler that knows only the BSDF could get in that
//    scene.
// Samples per shading point: N light + N BSDF samples with "mis", N BSDF samples with "bsdf";
// the indirect setups also start N paths per shading point, so that "4N" scales every sample.
// Every render places its pixel samples alike (kPixelSampleSeed): the seeds change the shading
// samples only.
//
// MSE is over the pixels where the reference has alpha > 0, of linear premultiplied radiance,
// the mean of R, G and B; and again over the hair pixels alone, those at least half covered by
// visible strands (a render of the curves' coverage, RenderOptions::curveCoverage, with the same
// pixel samples), where the ground, walls and head, sampled alike by both, do not dilute the
// hair sampler's difference. Each reference is the mean of two half-sample renders with different
// seeds; a quarter of their squared difference estimates the reference's own variance, which a
// measured MSE contains and which is subtracted (and printed, as a fraction of it).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <sys/resource.h>

#include <OpenImageIO/imagebuf.h>

#include "app/canvas.h"
#include "app/command_line.h"
#include "app/image_file.h"
#include "app/lobe_plot.h"
#include "app/machine_info.h"
#include "reyes/renderer.h"
#include "reyes/rib/diagnostics.h"
#include "reyes/scene_builder.h"

#ifndef HAIRREYES_LIGHTING_SCENES
#define HAIRREYES_LIGHTING_SCENES "app/examples/lighting"
#endif

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A scene and how it is measured. The crop window frames the hair (the claim is about hair
// shading; the matte ground, walls and head are sampled by the cosine with either strategy).
struct Setup {
  std::string_view name;
  std::string_view file;
  std::string_view description;
  bool indirect;                // maxdepth > 1: "bsdf" by default; N paths per shading point
  int width, height;            // Format of the benchmark renders (the scene's aspect)
  std::array<float, 4> crop;    // CropWindow of the benchmark renders
  std::array<float, 4> detail;  // the part of the crop shown in the comparison picture
  bool targetFourTimes;  // the issue asks for >= 4x lower MSE at equal samples here, with "bsdf"
};

// clang-format off
constexpr Setup kSetups[] = {
    {"area", "area_lighting.rib", "area light, direct only", false, 320, 180,
     {0.3, 0.7, 0.12, 0.92}, {0.1, 0.9, 0.1, 0.9}, false},
    {"env", "env_lighting.rib", "environment light, direct only", false, 320, 180,
     {0.3, 0.7, 0.12, 0.92}, {0.1, 0.9, 0.1, 0.9}, true},
    {"area_gi", "area_gi.rib", "area light, global illumination", true, 320, 180,
     {0.3, 0.7, 0.12, 0.92}, {0.1, 0.9, 0.1, 0.9}, false},
    {"env_gi", "env_gi.rib", "environment light, global illumination", true, 320, 180,
     {0.3, 0.7, 0.12, 0.92}, {0.1, 0.9, 0.1, 0.9}, true},
    {"cornell", "cornell_hair.rib", "Cornell box with a hair ball, global illumination", true,
     200, 200, {0.2, 0.8, 0.3, 0.9}, {0.1, 0.9, 0.05, 0.95}, false},
    {"scalp", "scalp_production.rib", "scalp, sky and key area light, global illumination", true,
     320, 180, {0.22, 0.78, 0.02, 0.72}, {0.05, 0.6, 0.02, 0.8}, false},
};
// clang-format on

struct Settings {
  float resolutionScale = 1;  // of each setup's benchmark Format
  int samples = 4;            // N
  // Reference samples = this x N, in two halves: testing.md's 64x for direct lighting. With
  // indirect lighting a reference also traces that many paths per point, and 64x would take
  // most of an hour here; 16x of the "mis" strategy is far less noisy than the "bsdf" renders
  // it is compared with (the printed "ref var" share says by how much).
  int referenceMultiple = 64;
  int referenceMultipleIndirect = 16;
  int multiple(const Setup& s) const {
    return s.indirect ? referenceMultipleIndirect : referenceMultiple;
  }
  int seeds = 3;
  // Pixel samples per axis, the scenes' own. Every render puts them at the same places
  // (kPixelSampleSeed), so their number does not add noise to what is measured.
  int pixelSamples = 4;
  std::string strategy;   // empty: "mis" and "bsdf" for direct lighting, "bsdf" with indirect
  bool yardstick = true;  // measure the tabulated yardstick too
  // Seeds of the yardstick (0: as many as the others). It costs some hundred renders' time per
  // seed with paths, and its MSE spreads less over the seeds than uniform's.
  int yardstickSeeds = 0;
  bool quick = false;
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "bench_lighting: %s\n", message.c_str());
  std::exit(1);
}

// Every render, references included, puts its pixel samples at the same places, so that the
// images differ in shading noise only: which strands a pixel sample sees is not what the BSDF
// sampler changes, and with thin hair that visibility noise would otherwise be a floor common to
// both samplers.
constexpr uint64_t kPixelSampleSeed = 1;

// What one render uses, on top of the scene file.
struct Config {
  std::string sampling;  // bsdfsampling: importance (ISHair), uniform, or tabulated (yardstick)
  std::string strategy;  // mis, bsdf
  int samples = 0;       // per shading point; also the paths per point when indirect
  uint64_t seed = 0;
  bool curveCoverage = false;  // render the strands' coverage instead of radiance
};

// Premultiplied linear RGBA of the crop window.
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;
  const float* at(int x, int y) const { return &rgba[4 * (size_t(y) * width + x)]; }
};

struct Rendered {
  Image image;
  double seconds = 0;       // render() wall time
  double cpuSeconds = 0;    // render() CPU time, all threads
  double shadeSeconds = 0;  // summed over threads
  uint64_t shadowRays = 0, indirectRays = 0, nonfinite = 0;
  int maxDepth = 1;
};

// User + system CPU seconds of this process so far: unlike wall time, barely changed by other
// jobs on a shared machine.
double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

Rendered renderOnce(const fs::path& scenePath, const Setup& setup, const Settings& settings,
                    const Config& config) {
  reyes::rib::Diagnostics diag(&std::cerr);
  reyes::Scene scene;
  const reyes::OptionOverrides overrides = [&](reyes::Camera& camera,
                                               reyes::RenderOptions& options) {
    // Same aspect as the scene's Format, so the default screen window frames the same view.
    camera.xResolution = std::max(1, int(std::lround(setup.width * settings.resolutionScale)));
    camera.yResolution = std::max(1, int(std::lround(setup.height * settings.resolutionScale)));
    camera.cropWindow = setup.crop;
    options.pixelSamplesX = options.pixelSamplesY = settings.pixelSamples;
    options.shadingSamples = config.samples;
    options.strategy = config.strategy;
    options.bsdfSampling = config.sampling;
    options.seed = config.seed;
    options.pixelSampleSeed = kPixelSampleSeed;
    options.threads = 0;  // all cores
    if (setup.indirect) options.indirectSamples = config.samples;
    options.curveCoverage = config.curveCoverage;
  };
  if (!reyes::loadScene(scenePath.string(), scene, diag, overrides) || diag.errorCount() > 0)
    fail("cannot load " + scenePath.string());
  Rendered out;
  out.maxDepth = scene.options.maxDepth;
  reyes::RenderStats stats;
  const auto start = Clock::now();
  const double cpuStart = cpuSeconds();
  const reyes::Framebuffer fb = reyes::render(scene, stats);
  out.cpuSeconds = cpuSeconds() - cpuStart;
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (diag.errorCount() > 0) fail("errors while rendering " + scenePath.string());
  out.shadeSeconds = stats.shadeSeconds;
  out.shadowRays = stats.shading.lighting.shadowRays;
  out.indirectRays = stats.shading.lighting.indirectRays;
  out.nonfinite = stats.shading.lighting.nonfiniteSamples + stats.shading.nonfiniteResults;
  out.image.width = fb.width();
  out.image.height = fb.height();
  out.image.rgba.reserve(4 * fb.pixels().size());
  for (const reyes::Pixel& p : fb.pixels())
    out.image.rgba.insert(out.image.rgba.end(), {p.r, p.g, p.b, p.a});
  return out;
}

// A reference: the mean of two renders of half the samples each, and per pixel an estimate of
// its variance: E[(a - b)^2] = 2 var(a), and the mean of the two has var(a) / 2, so the
// estimate is ((a - b) / 2)^2, averaged over R, G and B.
struct Reference {
  Image image;
  std::vector<double> variance;
  double seconds = 0;
  int maxDepth = 1;
};

Reference makeReference(const fs::path& scene, const Setup& setup, const Settings& settings,
                        bool importance) {
  const std::string sampling = importance ? "importance" : "uniform";
  const int half = std::max(1, settings.multiple(setup) * settings.samples / 2);
  const std::string strategy = "mis";
  // Seeds of their own, apart from the measured renders' and from the other reference's, so
  // that the two references are independent estimates.
  const uint64_t seed = importance ? 1001 : 2001;
  const Rendered a = renderOnce(scene, setup, settings, {sampling, strategy, half, seed});
  const Rendered b = renderOnce(scene, setup, settings, {sampling, strategy, half, seed + 1});
  Reference ref;
  ref.seconds = a.seconds + b.seconds;
  ref.maxDepth = a.maxDepth;
  ref.image = a.image;
  const size_t n = size_t(a.image.width) * a.image.height;
  ref.variance.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 4; ++c)
      ref.image.rgba[4 * i + c] = 0.5f * (a.image.rgba[4 * i + c] + b.image.rgba[4 * i + c]);
    for (int c = 0; c < 3; ++c) {
      const double d = 0.5 * (double(a.image.rgba[4 * i + c]) - b.image.rgba[4 * i + c]);
      ref.variance[i] += d * d / 3;
    }
  }
  return ref;
}

// The pixels an error is measured over: where both references have alpha > 0, so that the two
// samplers are measured over the same pixels.
struct Mask {
  std::vector<uint32_t> pixels;
};

Mask makeMask(const Reference& a, const Reference& b) {
  Mask m;
  for (size_t i = 0; i < a.variance.size(); ++i)
    if (a.image.rgba[4 * i + 3] > 0 && b.image.rgba[4 * i + 3] > 0)
      m.pixels.push_back(static_cast<uint32_t>(i));
  return m;
}

// The pixels of `mask` that visible strands cover at least half of.
constexpr float kHairPixelCoverage = 0.5f;

Mask hairPixels(const Image& coverage, const Mask& mask) {
  Mask m;
  for (const uint32_t i : mask.pixels) {
    const float* c = &coverage.rgba[4 * i];
    if ((c[0] + c[1] + c[2]) / 3 >= kHairPixelCoverage) m.pixels.push_back(i);
  }
  return m;
}

// Mean over the mask of the squared error per pixel and channel (R, G, B).
double meanSquaredError(const Image& x, const Image& ref, const Mask& mask) {
  double sum = 0;
  for (const uint32_t i : mask.pixels) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(x.rgba[4 * i + c]) - ref.rgba[4 * i + c];
      sum += d * d;
    }
  }
  return mask.pixels.empty() ? 0 : sum / (3.0 * double(mask.pixels.size()));
}

double meanVariance(const Reference& ref, const Mask& mask) {
  if (mask.pixels.empty()) return 0;
  double sum = 0;
  for (const uint32_t i : mask.pixels)
    sum += ref.variance[i];
  return sum / double(mask.pixels.size());
}

// Mean and sample standard deviation.
struct Spread {
  double mean = 0, sd = 0;
};
Spread spread(const std::vector<double>& v) {
  Spread s;
  for (double x : v)
    s.mean += x;
  s.mean /= double(v.size());
  if (v.size() > 1) {
    for (double x : v)
      s.sd += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(s.sd / double(v.size() - 1));
  }
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The strategies measured in a setup: "mis" and "bsdf" for direct lighting (the issue asks for
// "mis" and sets its 4x target "with BSDF sampling"), "bsdf" with indirect lighting.
std::vector<std::string> testedStrategies(const Setup& setup, const Settings& settings) {
  if (!settings.strategy.empty()) return {settings.strategy};
  if (setup.indirect) return {"bsdf"};
  return {"mis", "bsdf"};
}

// One sampler at one sample count over the seeds.
struct Series {
  std::vector<double> mse;      // reference variance subtracted
  std::vector<double> hairMse;  // the same over the hair pixels
  std::vector<double> seconds, cpuSeconds, shadeSeconds;
  uint64_t shadowRays = 0, indirectRays = 0, nonfinite = 0;
  Image first;  // the render of the first seed, for the picture
};

// One setup measured with one strategy.
struct SetupResult {
  const Setup* setup = nullptr;
  std::string strategy;
  int maxDepth = 1;
  Mask mask, hairMask;
  Reference refImportance, refUniform;
  double varianceImportance = 0, varianceUniform = 0;  // of the references, over the mask
  double referenceAgreement = 0;  // |refI - refU|^2 / (varI + varU); about 1 if both unbiased
  Series importanceN, importance4N, uniformN, uniform4N;
  // The yardstick at N: hair sampled at every shading point and path vertex as close to exactly
  // in proportion to f cos as shading/tabulated_bsdf.h's table allows.
  Series tabulatedN;
  bool hasYardstick() const { return !tabulatedN.mse.empty(); }
};

Series measure(const fs::path& scene, const Setup& setup, const Settings& settings,
               const std::string& sampling, const std::string& strategy, int samples, int seeds,
               const Reference& ref, const Mask& mask, const Mask& hairMask) {
  const double referenceVariance = meanVariance(ref, mask);
  const double hairReferenceVariance = meanVariance(ref, hairMask);
  Series s;
  for (int k = 0; k < seeds; ++k) {
    const Config config{sampling, strategy, samples, static_cast<uint64_t>(k + 1)};
    Rendered r = renderOnce(scene, setup, settings, config);
    s.mse.push_back(meanSquaredError(r.image, ref.image, mask) - referenceVariance);
    s.hairMse.push_back(meanSquaredError(r.image, ref.image, hairMask) - hairReferenceVariance);
    s.seconds.push_back(r.seconds);
    s.cpuSeconds.push_back(r.cpuSeconds);
    s.shadeSeconds.push_back(r.shadeSeconds);
    s.shadowRays += r.shadowRays;
    s.indirectRays += r.indirectRays;
    s.nonfinite += r.nonfinite;
    if (k == 0) s.first = std::move(r.image);
  }
  return s;
}

std::vector<SetupResult> runSetup(const fs::path& dir, const Setup& setup,
                                  const Settings& settings) {
  const fs::path scene = dir / setup.file;
  const auto progress = [&](const std::string& what) {
    std::fprintf(stderr, "%s: %s ...\n", std::string(setup.name).c_str(), what.c_str());
  };
  progress("references");
  SetupResult base;
  base.setup = &setup;
  base.refImportance = makeReference(scene, setup, settings, true);
  base.refUniform = makeReference(scene, setup, settings, false);
  base.maxDepth = base.refImportance.maxDepth;
  base.mask = makeMask(base.refImportance, base.refUniform);
  if (base.mask.pixels.empty()) fail(std::string(setup.name) + ": the references are empty");
  const Config coverage{"importance", "mis", 1, 0, true};
  base.hairMask = hairPixels(renderOnce(scene, setup, settings, coverage).image, base.mask);
  base.varianceImportance = meanVariance(base.refImportance, base.mask);
  base.varianceUniform = meanVariance(base.refUniform, base.mask);
  base.referenceAgreement =
      meanSquaredError(base.refImportance.image, base.refUniform.image, base.mask) /
      (base.varianceImportance + base.varianceUniform);

  std::vector<SetupResult> results;
  const int n = settings.samples;
  for (const std::string& strategy : testedStrategies(setup, settings)) {
    SetupResult r = base;
    r.strategy = strategy;
    // ISHair and the yardstick are measured against the uniform reference, uniform against the
    // ISHair one.
    const auto series = [&](const char* sampling, int samples, int seeds) {
      const Reference& ref =
          std::string_view(sampling) == "uniform" ? r.refImportance : r.refUniform;
      return measure(scene, setup, settings, sampling, strategy, samples, seeds, ref, r.mask,
                     r.hairMask);
    };
    progress("ISHair, " + strategy);
    r.importanceN = series("importance", n, settings.seeds);
    r.importance4N = series("importance", 4 * n, settings.seeds);
    progress("uniform, " + strategy);
    r.uniformN = series("uniform", n, settings.seeds);
    r.uniform4N = series("uniform", 4 * n, settings.seeds);
    if (settings.yardstick) {
      progress("tabulated yardstick, " + strategy);
      const int seeds = settings.yardstickSeeds > 0 ? settings.yardstickSeeds : settings.seeds;
      r.tabulatedN = series("tabulated", n, seeds);
    }
    results.push_back(std::move(r));
  }
  return results;
}

// ---- the comparison picture -------------------------------------------------------------------

float srgbEncode(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

constexpr app::Rgb kBackground{0.12f, 0.12f, 0.13f};
constexpr app::Rgb kText{0.92f, 0.92f, 0.92f};
constexpr app::Rgb kDimText{0.62f, 0.63f, 0.65f};
// The crops are shown over a mid grey (linear 0.18), so that dark hair stays visible.
constexpr float kCropBackground = 0.18f;
constexpr int kCellTarget = 180;    // pixels: each row's crops are enlarged to about this size
constexpr int kMinCellWidth = 172;  // room for the labels
constexpr int kGap = 10, kMargin = 14, kTitleSize = 16, kLabelSize = 13, kRowTitle = 24,
              kLabelHeight = 38;

struct CropBox {
  int x0, y0, x1, y1;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

CropBox detailBox(const Setup& setup, const Image& image) {
  const auto edge = [](float f, int size) {
    return std::clamp(static_cast<int>(std::lround(f * size)), 0, size);
  };
  return {edge(setup.detail[0], image.width), edge(setup.detail[2], image.height),
          edge(setup.detail[1], image.width), edge(setup.detail[3], image.height)};
}

// Nearest-neighbour enlargement, so that the noise shows pixel by pixel as in the seed's slides.
int zoomFor(CropBox b) {
  return std::max(1, int(std::lround(double(kCellTarget) / std::max(b.width(), b.height()))));
}

void drawCrop(app::Canvas& canvas, const Image& image, CropBox box, int zoom, int left, int top) {
  for (int y = box.y0; y < box.y1; ++y) {
    for (int x = box.x0; x < box.x1; ++x) {
      const float* p = image.at(x, y);
      const float under = (1 - std::clamp(p[3], 0.0f, 1.0f)) * kCropBackground;
      const app::Rgb c{srgbEncode(p[0] + under), srgbEncode(p[1] + under),
                       srgbEncode(p[2] + under)};
      const float px = float(left + (x - box.x0) * zoom), py = float(top + (y - box.y0) * zoom);
      canvas.fillRect({px, py, px + float(zoom), py + float(zoom)}, c);
    }
  }
}

std::string scientific(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2g", v);
  return buffer;
}

std::string rowTitle(const SetupResult& r) {
  return std::string(r.setup->name) + ": " + std::string(r.setup->description) + ", maxdepth " +
         std::to_string(r.maxDepth) + ", strategy " + r.strategy;
}

// Rows of "reference | ISHair (N) | uniform (4N) | uniform (N)", and "| perfect (N)" where the
// yardstick was measured, labelled with the mean MSE and its ratio to ISHair's at N.
void writeComparison(const std::vector<SetupResult>& results, const Settings& settings,
                     const std::string& path) {
  if (results.empty()) return;
  const app::Canvas measure(1, 1, kBackground, app::kChartFont);
  int cellW = kMinCellWidth, cellH = 0, titleW = 0, columns = 4;
  for (const SetupResult& r : results) {
    if (r.hasYardstick()) columns = 5;
    const CropBox b = detailBox(*r.setup, r.importanceN.first);
    cellW = std::max(cellW, b.width() * zoomFor(b));
    cellH = std::max(cellH, b.height() * zoomFor(b));
    titleW = std::max(titleW, int(measure.textWidth(rowTitle(r), kTitleSize)));
  }
  const int rowH = kRowTitle + kLabelHeight + cellH + kGap;
  const int width = 2 * kMargin + std::max(columns * cellW + (columns - 1) * kGap, titleW);
  const int height = 2 * kMargin + int(results.size()) * rowH - kGap;
  app::Canvas canvas(width, height, kBackground, app::kChartFont);
  const int n = settings.samples;
  for (size_t row = 0; row < results.size(); ++row) {
    const SetupResult& r = results[row];
    const int top = kMargin + int(row) * rowH;
    canvas.text({float(kMargin), float(top + kTitleSize)}, rowTitle(r), kTitleSize, kText);
    struct Cell {
      std::string label, detail;
      const Image* image;
    };
    const double mseIn = spread(r.importanceN.mse).mean;
    const auto relative = [&](double mse) {
      char b[48];
      std::snprintf(b, sizeof b, "MSE %s (%.2fx)", scientific(mse).c_str(), mse / mseIn);
      return std::string(b);
    };
    std::vector<Cell> cells = {
        {"reference", "ISHair mis, " + std::to_string(settings.multiple(*r.setup) * n) + " spp",
         &r.refImportance.image},
        {"ISHair, N = " + std::to_string(n), "MSE " + scientific(mseIn), &r.importanceN.first},
        {"uniform, 4N = " + std::to_string(4 * n), relative(spread(r.uniform4N.mse).mean),
         &r.uniform4N.first},
        {"uniform, N = " + std::to_string(n), relative(spread(r.uniformN.mse).mean),
         &r.uniformN.first},
    };
    if (r.hasYardstick())
      cells.push_back({"perfect sampling, N = " + std::to_string(n),
                       relative(spread(r.tabulatedN.mse).mean), &r.tabulatedN.first});
    for (size_t c = 0; c < cells.size(); ++c) {
      const int left = kMargin + int(c) * (cellW + kGap);
      const int labelTop = top + kRowTitle;
      canvas.text({float(left), float(labelTop + kLabelSize)}, cells[c].label, kLabelSize, kText);
      canvas.text({float(left), float(labelTop + 2 * kLabelSize + 4)}, cells[c].detail, kLabelSize,
                  kDimText);
      const CropBox box = detailBox(*r.setup, *cells[c].image);
      drawCrop(canvas, *cells[c].image, box, zoomFor(box), left, labelTop + kLabelHeight);
    }
  }
  if (const std::string why =
          app::writeImageAtomically(canvas.image(), path, OIIO::TypeDesc::UINT8);
      !why.empty())
    fail(why);
  std::printf("wrote %s\n", path.c_str());
}

// ---- the report -------------------------------------------------------------------------------

std::string mseText(const Series& s) {
  const Spread m = spread(s.mse);
  char b[64];
  std::snprintf(b, sizeof b, "%.3e +-%4.1f%%", m.mean, m.mean > 0 ? 100 * m.sd / m.mean : 0.0);
  return b;
}

// The figures of one setup. Times are CPU seconds of render() (all threads, medians over the
// seeds): on a machine shared with other jobs they are steadier than wall time, which is
// printed beside them.
struct Figures {
  double in, i4n, un, u4n;      // mean MSE: ISHair and uniform at N and 4N
  double tin, ti4n, tun, tu4n;  // CPU seconds
  double tabulatedN;            // mean MSE of the yardstick at N, 0 if not run
  // Relative standard error of ratio(), from the spread of both MSEs over the seeds: the MSE of
  // one render is dominated by its rarest bright samples, so few seeds leave ratios uncertain.
  double ratioError;
  // The same MSEs over the hair pixels alone (0 when there are none), and U/I's error there.
  double hairIn, hairUn, hairU4n, hairTabulatedN;
  double hairRatioError;
  double ratio() const { return un / in; }                       // at equal samples N
  double ratio4N() const { return i4n > 0 ? u4n / i4n : 0; }     // at equal samples 4N
  double versusUniform4N() const { return u4n / in; }            // >= 1: ISHair(N) as good
  double efficiency() const { return (un * tun) / (in * tin); }  // 1/(MSE t) ISHair / uniform
  double efficiency4N() const { return (u4n * tu4n) / (i4n * ti4n); }
  double fallI() const { return in / i4n; }  // MSE(N) / MSE(4N)
  double fallU() const { return un / u4n; }
  double hairRatio() const { return hairUn / hairIn; }
  double hairVersusUniform4N() const { return hairU4n / hairIn; }
  double hairEfficiency() const { return (hairUn * tun) / (hairIn * tin); }
};

// Relative standard error of the mean of a series.
double relativeError(const std::vector<double>& v) {
  const Spread s = spread(v);
  return s.mean > 0 ? s.sd / (s.mean * std::sqrt(double(v.size()))) : 0;
}

Figures figures(const SetupResult& r) {
  return {spread(r.importanceN.mse).mean,
          spread(r.importance4N.mse).mean,
          spread(r.uniformN.mse).mean,
          spread(r.uniform4N.mse).mean,
          median(r.importanceN.cpuSeconds),
          median(r.importance4N.cpuSeconds),
          median(r.uniformN.cpuSeconds),
          median(r.uniform4N.cpuSeconds),
          r.hasYardstick() ? spread(r.tabulatedN.mse).mean : 0.0,
          std::hypot(relativeError(r.importanceN.mse), relativeError(r.uniformN.mse)),
          spread(r.importanceN.hairMse).mean,
          spread(r.uniformN.hairMse).mean,
          spread(r.uniform4N.hairMse).mean,
          r.hasYardstick() ? spread(r.tabulatedN.hairMse).mean : 0.0,
          std::hypot(relativeError(r.importanceN.hairMse), relativeError(r.uniformN.hairMse))};
}

bool hasFourTimesTarget(const SetupResult& r) {
  return r.setup->targetFourTimes && r.strategy == "bsdf";
}

std::string caseName(const SetupResult& r) {
  return std::string(r.setup->name) + "/" + r.strategy;
}

struct Verdict {
  bool fourTimes = true, beatsUniform4N = true, efficiency = true;
};

Verdict verdict(const SetupResult& r) {
  const Figures f = figures(r);
  Verdict v;
  v.fourTimes = !hasFourTimesTarget(r) || f.ratio() >= 4;
  v.beatsUniform4N = f.versusUniform4N() >= 1;
  v.efficiency = f.efficiency() >= 3;
  return v;
}

void printSetup(const SetupResult& r, const Settings& settings) {
  const int n = settings.samples;
  const Figures f = figures(r);
  std::printf("\n== %s: %s, %s, maxdepth %d, strategy %s, N = %d%s, %zu pixels\n",
              std::string(r.setup->name).c_str(), std::string(r.setup->file).c_str(),
              std::string(r.setup->description).c_str(), r.maxDepth, r.strategy.c_str(), n,
              r.setup->indirect ? " (and N paths per point)" : "", r.mask.pixels.size());
  std::printf(
      "   references (mis, %dN = %d in two halves): ISHair %.1f s, variance %.2e; "
      "uniform %.1f s, variance %.2e\n",
      settings.multiple(*r.setup), settings.multiple(*r.setup) * n, r.refImportance.seconds,
      r.varianceImportance, r.refUniform.seconds, r.varianceUniform);
  std::printf(
      "   reference agreement |refI - refU|^2 / (varI + varU) = %.2f (about 1 when both "
      "are unbiased)\n",
      r.referenceAgreement);
  std::printf("   %-8s %5s %-20s %7s %8s %8s %9s %11s %11s\n", "sampler", "spp", "MSE (mean +-sd)",
              "ref var", "cpu s", "wall s", "shade ts", "shadow rays", "path rays");
  // ISHair is measured against the uniform reference, uniform against the ISHair one.
  const auto line = [&](const char* name, int spp, const Series& s, double referenceVariance) {
    const double mean = spread(s.mse).mean;
    const double share = 100 * referenceVariance / (mean + referenceVariance);
    const double count = double(s.seconds.size());
    std::printf("   %-8s %5d %-20s %6.0f%% %8.3f %8.3f %9.3f %11.3g %11.3g\n", name, spp,
                mseText(s).c_str(), share, median(s.cpuSeconds), median(s.seconds),
                median(s.shadeSeconds), double(s.shadowRays) / count,
                double(s.indirectRays) / count);
  };
  line("ISHair", n, r.importanceN, r.varianceUniform);
  line("ISHair", 4 * n, r.importance4N, r.varianceUniform);
  line("uniform", n, r.uniformN, r.varianceImportance);
  line("uniform", 4 * n, r.uniform4N, r.varianceImportance);
  if (r.hasYardstick()) line("tabul.", n, r.tabulatedN, r.varianceUniform);
  std::printf(
      "   MSE uniform/ISHair at equal samples: %.2f at N (+-%.0f%%, standard error over the "
      "seeds), %.2f at 4N\n",
      f.ratio(), 100 * f.ratioError, f.ratio4N());
  std::printf(
      "   uniform(4N)/ISHair(N) MSE: %.2f (>= 1: ISHair with N at least as good as "
      "uniform with 4N)\n",
      f.versusUniform4N());
  std::printf(
      "   CPU time ISHair/uniform: %.2f at N, %.2f at 4N; efficiency 1/(MSE t) "
      "ISHair/uniform: %.2f at N, %.2f at 4N\n",
      f.tin / f.tun, f.ti4n / f.tu4n, f.efficiency(), f.efficiency4N());
  if (r.hasYardstick())
    std::printf(
        "   yardstick (samples ~ f cos, tabulated): MSE uniform/tabulated %.2f at N, "
        "uniform(4N)/tabulated(N) %.2f, ISHair/tabulated %.2f (what perfect BSDF importance "
        "sampling gives here)\n",
        f.un / f.tabulatedN, f.u4n / f.tabulatedN, f.in / f.tabulatedN);
  std::printf(
      "   MSE(N)/MSE(4N): ISHair %.2f, uniform %.2f (4 for independent samples, more "
      "with stratification; well below 4 would mean a bias or a noise floor)\n",
      f.fallI(), f.fallU());
  if (!r.hairMask.pixels.empty()) {
    std::printf(
        "   over the %zu hair pixels (>= %.0f%% covered by strands): MSE uniform/ISHair %.2f "
        "(+-%.0f%%), uniform(4N)/ISHair(N) %.2f, efficiency ISHair/uniform %.2f",
        r.hairMask.pixels.size(), 100 * kHairPixelCoverage, f.hairRatio(), 100 * f.hairRatioError,
        f.hairVersusUniform4N(), f.hairEfficiency());
    if (r.hasYardstick())
      std::printf(", uniform/tabulated %.2f, ISHair/tabulated %.2f", f.hairUn / f.hairTabulatedN,
                  f.hairIn / f.hairTabulatedN);
    std::printf("\n");
  }
  const uint64_t nonfinite = r.importanceN.nonfinite + r.importance4N.nonfinite +
                             r.uniformN.nonfinite + r.uniform4N.nonfinite + r.tabulatedN.nonfinite;
  if (nonfinite > 0)
    std::printf("   non-finite samples dropped: %llu\n", (unsigned long long)nonfinite);
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

constexpr app::OptionSpec kOptions[] = {
    {"--quick", "", 0, "",
     "a very short run (smoke check): small images, N = 2, 8x and 4x\nreferences, 2 seeds"},
    {"--setups", "", 1, "a,b",
     "setups to run (default all): area, env, area_gi, env_gi, "
     "cornell, scalp"},
    {"--out", "", 1, "DIR", "write the comparison pictures (PNG) into DIR"},
    {"--seeds", "", 1, "K", "seeds per measurement (default 3)"},
    {"--samples", "", 1, "N", "base sample count N (default 4)"},
    {"--strategy", "", 1, "mis|light|bsdf",
     "test this direct-lighting strategy in every setup (default: mis\nand bsdf for direct "
     "lighting, bsdf with indirect lighting)"},
    {"--pixel-samples", "", 1, "P", "P x P pixel samples (default 4)"},
    {"--no-yardstick", "", 0, "", "skip the tabulated yardstick (most of the time)"},
    {"--yardstick-seeds", "", 1, "K", "seeds of the yardstick (default: as --seeds)"},
    {"--scenes", "", 1, "DIR", "the scene folder (default: the source's app/examples/lighting)"},
    {"--help", "-h", 0, "", "show this help"},
};

int run(const std::vector<std::string>& args) {
  const app::ParsedOptions options = app::parseOptions(args, kOptions);
  if (options.has("--help")) {
    std::cout << "usage: bench_lighting [options]\n\nISHair against uniform BSDF sampling on the "
                 "lighting examples: MSE at equal samples, efficiency, 1/N.\n\noptions:\n"
              << app::formatOptionHelp(kOptions);
    return 0;
  }
  if (!options.positional().empty())
    throw app::UsageError("unexpected argument '" + options.positional().front() + "'");
  Settings settings;
  if (options.has("--quick")) {
    settings.quick = true;
    settings.resolutionScale = 0.35f;
    settings.samples = 2;
    settings.referenceMultiple = 8;
    settings.referenceMultipleIndirect = 4;
    settings.seeds = 2;
  }
  settings.seeds = static_cast<int>(options.integer("--seeds", settings.seeds, 1, 1000));
  settings.samples = static_cast<int>(options.integer("--samples", settings.samples, 1, 4096));
  settings.pixelSamples =
      static_cast<int>(options.integer("--pixel-samples", settings.pixelSamples, 1, 64));
  if (options.has("--strategy"))
    settings.strategy = options.choice("--strategy", {"mis", "light", "bsdf"}, "mis");
  settings.yardstick = !options.has("--no-yardstick");
  settings.yardstickSeeds =
      static_cast<int>(options.integer("--yardstick-seeds", settings.yardstickSeeds, 1, 1000));
  const fs::path sceneDir = options.text("--scenes", HAIRREYES_LIGHTING_SCENES);
  const std::string outDir = options.text("--out", "");

  std::vector<const Setup*> setups;
  if (options.has("--setups")) {
    for (const std::string& name : splitList(options.requiredText("--setups"))) {
      const auto it = std::find_if(std::begin(kSetups), std::end(kSetups),
                                   [&](const Setup& s) { return s.name == name; });
      if (it == std::end(kSetups)) throw app::UsageError("unknown setup '" + name + "'");
      setups.push_back(&*it);
    }
  } else {
    for (const Setup& s : kSetups)
      setups.push_back(&s);
  }

  std::printf("Lighting benchmark: ISHair importance sampling against uniform sphere sampling\n");
  std::printf("machine: %s\n", app::machineDescription().c_str());
  std::printf("threads: all cores (%u)\n", std::thread::hardware_concurrency());
  std::printf("scenes: %s\n", sceneDir.c_str());
  std::printf(
      "renders: each setup's Format x %.2g and crop window, %dx%d pixel samples; N = %d; "
      "%d seeds (the yardstick %d); references with strategy mis and the other BSDF sampling "
      "at %dx N (direct lighting) and %dx N (indirect)%s\n",
      settings.resolutionScale, settings.pixelSamples, settings.pixelSamples, settings.samples,
      settings.seeds, settings.yardstickSeeds > 0 ? settings.yardstickSeeds : settings.seeds,
      settings.referenceMultiple, settings.referenceMultipleIndirect,
      settings.quick ? " -- QUICK: a smoke check, references far below testing.md's 64x"
      : settings.referenceMultipleIndirect < 64
          ? " -- the indirect references are below testing.md's 64x, for time"
          : "");
  std::printf(
      "spp: per shading point; mis = N light + N BSDF samples, bsdf = N BSDF samples and N "
      "paths. cpu s / wall s: render() CPU (all threads) and wall seconds, medians over the "
      "seeds; shade ts: shading thread-seconds. MSE: reference variance subtracted; 'ref var' = "
      "its share of the raw MSE\n");
  std::fflush(stdout);

  const auto start = Clock::now();
  std::vector<SetupResult> results;
  std::vector<Verdict> verdicts;
  for (const Setup* s : setups) {
    for (SetupResult& r : runSetup(sceneDir, *s, settings)) {
      printSetup(r, settings);
      verdicts.push_back(verdict(r));
      std::fflush(stdout);
      if (!outDir.empty()) {
        fs::create_directories(outDir);
        const std::string name = "compare_" + std::string(s->name) + "_" + r.strategy + ".png";
        writeComparison({r}, settings, (fs::path(outDir) / name).string());
      }
      results.push_back(std::move(r));
    }
  }

  std::printf("\n== summary (N = %d; MSE means over %d seeds; time ratios of CPU seconds)\n",
              settings.samples, settings.seeds);
  std::printf("%-8s %5s %-8s %11s %11s %8s %5s %11s %9s %10s %8s %8s %8s %11s %8s %5s %8s\n",
              "setup", "depth", "strategy", "MSE ISHair", "MSE unif", "U/I", "+-", "U(4N)/I(N)",
              "time I/U", "effic I/U", "1/N I", "1/N U", "U/T", "U(4N)/T(N)", "hair U/I", "+-",
              "hair U/T");
  for (const SetupResult& r : results) {
    const Figures f = figures(r);
    std::printf("%-8s %5d %-8s %11.3e %11.3e %8.2f %4.0f%% %11.2f %9.2f %10.2f %8.2f %8.2f",
                std::string(r.setup->name).c_str(), r.maxDepth, r.strategy.c_str(), f.in, f.un,
                f.ratio(), 100 * f.ratioError, f.versusUniform4N(), f.tin / f.tun, f.efficiency(),
                f.fallI(), f.fallU());
    if (r.hasYardstick())
      std::printf(" %8.2f %11.2f", f.un / f.tabulatedN, f.u4n / f.tabulatedN);
    else
      std::printf(" %8s %11s", "-", "-");
    if (r.hairMask.pixels.empty())
      std::printf(" %8s %5s %8s\n", "-", "", "-");
    else if (r.hasYardstick())
      std::printf(" %8.2f %4.0f%% %8.2f\n", f.hairRatio(), 100 * f.hairRatioError,
                  f.hairUn / f.hairTabulatedN);
    else
      std::printf(" %8.2f %4.0f%% %8s\n", f.hairRatio(), 100 * f.hairRatioError, "-");
  }
  std::printf(
      "+-: relative standard error of U/I over the seeds. T: the tabulated yardstick, samples "
      "in proportion to f cos: what perfect BSDF sampling would give. hair: over the pixels at "
      "least half covered by strands\n");
  std::printf("\nacceptance targets (issue):\n");
  bool fourAll = true, beatAll = true, effAll = true;
  std::string fourSetups;
  for (size_t k = 0; k < results.size(); ++k) {
    if (hasFourTimesTarget(results[k])) {
      fourSetups += (fourSetups.empty() ? "" : ", ") + caseName(results[k]);
      fourAll = fourAll && verdicts[k].fourTimes;
    }
    beatAll = beatAll && verdicts[k].beatsUniform4N;
    effAll = effAll && verdicts[k].efficiency;
  }
  const auto mark = [](bool ok) { return ok ? "MET" : "NOT MET"; };
  const auto failing = [&](auto member) {
    std::string s;
    for (size_t k = 0; k < results.size(); ++k)
      if (!(verdicts[k].*member)) s.append(" ").append(caseName(results[k]));
    return s.empty() ? std::string() : " (fails:" + s + ")";
  };
  if (!fourSetups.empty())
    std::printf("  ISHair >= 4x lower MSE at equal samples in %s: %s%s\n", fourSetups.c_str(),
                mark(fourAll), failing(&Verdict::fourTimes).c_str());
  std::printf("  ISHair with N at least as good as uniform with 4N, everywhere: %s%s\n",
              mark(beatAll), failing(&Verdict::beatsUniform4N).c_str());
  std::printf("  equal-time efficiency >= 3x, everywhere: %s%s\n", mark(effAll),
              failing(&Verdict::efficiency).c_str());
  if (!outDir.empty() && results.size() > 1)
    writeComparison(results, settings, (fs::path(outDir) / "comparison.png").string());
  std::printf("total benchmark time: %.0f s\n",
              std::chrono::duration<double>(Clock::now() - start).count());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const app::UsageError& e) {
    std::fprintf(stderr, "bench_lighting: %s\nRun 'bench_lighting --help' for usage.\n", e.what());
    return app::kUsageExitStatus;
  }
}
