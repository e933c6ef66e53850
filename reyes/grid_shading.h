// Shades a whole grid at once, in stages: the material constants were made once per material
// (HairBsdf); the fibre frame and the hair point constants are made once per shading point;
// then direct lighting draws all light and BSDF samples of the grid, traces all of its shadow
// rays in one batch and adds up, and indirect lighting advances all of the grid's paths a
// bounce at a time.
#pragma once

#include <cstdint>

#include "reyes/camera.h"
#include "reyes/grid.h"
#include "reyes/scene_lighting.h"
#include "shading/direct_lighting.h"

namespace reyes {

struct ShadingStats {
  uint64_t shadingPoints = 0;
  uint64_t nonfiniteResults = 0;  // shaded colours that were not finite and were dropped
  double prepareSeconds = 0;      // per-point BSDF constants
  shading::LightingStats lighting;

  ShadingStats& operator+=(const ShadingStats& o) {
    shadingPoints += o.shadingPoints;
    nonfiniteResults += o.nonfiniteResults;
    prepareSeconds += o.prepareSeconds;
    lighting += o.lighting;
    return *this;
  }
};

// Fills grid.Ci (premultiplied by opacity) and grid.Oi from the grid's surface shader.
void shadeGrid(ShadingGrid& grid, const Camera& camera, const SceneLighting& lighting,
               ShadingStats& stats);

// Fills grid.Oi as shadeGrid does and grid.Ci with the grid's coverage by curves: Oi on a curve
// strip, 0 on a surface, so that the hidden image's colour is the share of each pixel covered by
// visible curves (surfaces in front of them hide them, as in the image). Lights are not used.
void shadeCurveCoverage(ShadingGrid& grid, ShadingStats& stats);

}  // namespace reyes
