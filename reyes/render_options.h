// Options of a render: what RIB's Option, PixelSamples, PixelFilter and the command line set.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "shading/bsdf.h"
#include "shading/color.h"

namespace reyes {

struct RenderOptions {
  int pixelSamplesX = 2, pixelSamplesY = 2;
  std::string filterName = "gaussian";
  float filterWidthX = 2, filterWidthY = 2;
  int bucketSizeX = 16, bucketSizeY = 16;  // Option "limits" "bucketsize"
  int gridSize = 256;                      // Option "limits" "gridsize"
  int eyeSplits = 10;                      // Option "limits" "eyesplits"
  shading::Color othreshold{0.996f, 0.996f, 0.996f};
  uint64_t seed = 0;  // Option "render" "seed"
  // The pixel-sample jitter's own seed, for programs that hold visibility fixed while the
  // shading seed changes (variance benchmarks); unset, `seed` drives both, as RIB specifies.
  std::optional<uint64_t> pixelSampleSeed;
  int threads = 0;  // 0: all cores

  // Option "shading" (interface.md, "Options"): used by lighting.
  int shadingSamples = 16;
  std::string strategy = "mis";  // mis, light, bsdf
  // How hair draws directions: importance, uniform; or "tabulated", which is not a RIB value:
  // programs set it (bench_lighting) to sample hair, at shading points and at path vertices, with
  // the yardstick of shading/tabulated_bsdf.h. Matte surfaces sample by the cosine whatever it is.
  std::string bsdfSampling = "importance";
  int maxDepth = 1;
  int indirectSamples = 4;

  // Not a RIB option: programs set it (bench_lighting) to render each pixel's coverage by curves
  // instead of its radiance (shadeCurveCoverage in reyes/grid_shading.h), with the same pixel
  // samples, so that an error can be measured over the pixels the hair covers.
  bool curveCoverage = false;
};

inline shading::BsdfSampling bsdfSamplingOf(const RenderOptions& o) {
  return o.bsdfSampling == "uniform" ? shading::BsdfSampling::Uniform
                                     : shading::BsdfSampling::Importance;
}

}  // namespace reyes
