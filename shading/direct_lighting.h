// Direct lighting of a batch of shading points (a grid, or the vertices of a bounce of many
// paths), in stages so that each runs over the whole batch: draw every light sample, evaluate
// the BSDF at them, draw every BSDF sample and find the light it sees, then trace all shadow
// rays in one batch and add up. Estimators (interface.md, "Options") for area and environment
// lights: "mis" combines N light samples and N BSDF samples with the power heuristic; "light"
// and "bsdf" use N of one kind. Every delta light is added by one exact sample with each.
#pragma once

#include <cstdint>
#include <span>

#include "shading/color.h"
#include "shading/ray_query.h"
#include "shading/shading_point.h"

namespace shading {

enum class LightingStrategy { Mis, Light, Bsdf };

struct DirectLightingOptions {
  LightingStrategy strategy = LightingStrategy::Mis;
  int samples = 16;
};

// Counters and the seconds spent in each stage, summed over calls.
struct LightingStats {
  uint64_t lightSamples = 0, bsdfSamples = 0;
  uint64_t shadowRays = 0, indirectRays = 0;
  uint64_t nonfiniteSamples = 0;  // samples whose contribution was not finite, dropped
  double sampleLightsSeconds = 0, sampleBsdfSeconds = 0, evalBsdfSeconds = 0;
  double shadowRaySeconds = 0, indirectRaySeconds = 0, hitShadingSeconds = 0;

  LightingStats& operator+=(const LightingStats& o);
};

// Adds each point's reflected direct radiance toward its wo to `radiance` (one per point).
// Points without a BSDF or lights get nothing. Samples come from patterns seeded by each point's
// sampleSeed, so results do not depend on how points are batched or on threads.
void addDirectLighting(std::span<const ShadingPoint> points, const RayQuery& rays,
                       const DirectLightingOptions& options, std::span<Color> radiance,
                       LightingStats& stats);

}  // namespace shading
