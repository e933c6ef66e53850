// Options of a render: what RIB's Option, PixelSamples, PixelFilter and the command line set.
#pragma once

#include <cstdint>
#include <string>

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
  int threads = 0;    // 0: all cores

  // Option "shading" (interface.md, "Options"): used by lighting.
  int shadingSamples = 16;
  std::string strategy = "mis";            // mis, light, bsdf
  std::string bsdfSampling = "importance";  // importance, uniform
  int maxDepth = 1;
  int indirectSamples = 4;
};

}  // namespace reyes
