// Shades a whole grid at once: material constants once per grid, the fibre frame and the hair
// point constants once per shading point, then the per-sample work.
//
// Until scene lights exist every grid is lit by one built-in headlight: a distant light at the
// eye whose irradiance on a surface facing it is pi, so that a matte surface facing the camera
// shows Kd * Cs and a hair shows pi * S(wo, wo) * cos(theta_o).
#pragma once

#include <cstdint>

#include "reyes/camera.h"
#include "reyes/grid.h"

namespace reyes {

struct ShadingStats {
  uint64_t shadingPoints = 0;
  uint64_t lightSamples = 0, bsdfSamples = 0;
  uint64_t shadowRays = 0, indirectRays = 0;
  uint64_t nonfiniteSamples = 0;  // shading results that were not finite and were dropped

  ShadingStats& operator+=(const ShadingStats& o) {
    shadingPoints += o.shadingPoints;
    lightSamples += o.lightSamples;
    bsdfSamples += o.bsdfSamples;
    shadowRays += o.shadowRays;
    indirectRays += o.indirectRays;
    nonfiniteSamples += o.nonfiniteSamples;
    return *this;
  }
};

// Fills grid.Ci (premultiplied by opacity) and grid.Oi from the grid's surface shader.
void shadeGrid(ShadingGrid& grid, const Camera& camera, ShadingStats& stats);

}  // namespace reyes
