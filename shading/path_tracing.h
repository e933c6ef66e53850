// Indirect lighting: paths traced from each shading point through the ray-traced scene, the BSDF
// drawing each bounce (ISHair or uniform, as the BSDFs were made), with direct lighting (light
// and BSDF samples combined as the options say) at every vertex. All paths of a batch advance a
// bounce at a time, so that every bounce is one batch of closest-hit rays, one call shading the
// hits and one batch of direct lighting.
//
// Russian roulette continues a path with probability min(1, max throughput component) and
// divides by it. The probability never exceeds 1 even where this hair model's albedo does (it is
// about 9 at normal incidence), which keeps the estimator unbiased.
#pragma once

#include <span>

#include "shading/direct_lighting.h"

namespace shading {

// What a renderer provides at ray hits.
class SceneShading {
 public:
  virtual ~SceneShading() = default;
  // The shading point at each hit, seen from the ray's origin: its BSDF (valid until the next
  // call) and lights; a point where nothing scatters has bsdf == nullptr. P, wo and the
  // geometry fields are filled in; sampleSeed is set by the caller.
  virtual void shadeHits(std::span<const Ray> rays, std::span<const RayHit> hits,
                         std::span<ShadingPoint> out) = 0;
};

struct IndirectLightingOptions {
  int maxDepth = 1;  // 1: none; N: up to N - 1 bounces
  int paths = 4;     // paths started per shading point
  // Direct lighting at the path vertices (one sample of each kind is the usual choice).
  DirectLightingOptions vertexLighting{LightingStrategy::Mis, 1};
  int rouletteDepth = 2;  // bounces before Russian roulette may end a path
};

// Adds each point's indirect radiance toward its wo to `radiance` (one per point).
void addIndirectLighting(std::span<const ShadingPoint> points, const RayQuery& rays,
                         SceneShading& scene, const IndirectLightingOptions& options,
                         std::span<Color> radiance, LightingStats& stats);

}  // namespace shading
