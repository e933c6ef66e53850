// The ray queries lighting asks of a renderer: batched shadow rays with coloured transmittance,
// and closest hits for indirect paths. The REYES renderer answers them with Embree
// (reyes/ray_scene.h); a renderer that embeds shading/ and hair/ brings its own implementation.
#pragma once

#include <cstdint>
#include <limits>
#include <span>

#include "shading/color.h"
#include "shading/vecmath.h"

namespace shading {

inline constexpr uint32_t kNoObject = ~0u;
inline constexpr uint32_t kAnyElement = ~0u;

// A piece of the ray-traced scene: an object (one Curves request, one surface) and an element of
// it (a curve's index within its request; kAnyElement for the whole object).
struct GeometryRef {
  uint32_t object = kNoObject;
  uint32_t element = kAnyElement;
  bool operator==(const GeometryRef&) const = default;
};

struct Ray {
  Vec3 origin;
  Vec3 direction;  // unit length
  float tMax = std::numeric_limits<float>::infinity();
  // The geometry the ray leaves from: hits on it closer than `selfDistance` are not hits, so
  // that a strand never shadows itself at its own shading point.
  GeometryRef self;
  float selfDistance = 0;
  // The light the ray is aimed at, or kNoObject: its own geometry never blocks it (the light's
  // sampled shape and the ray-traced tessellation of it differ by a little).
  uint32_t target = kNoObject;
};

struct RayHit {
  bool hit = false;
  float t = 0;
  Vec3 P;  // hit position
  // Unit geometric normal. On a curve it faces the ray's origin (a ribbon has no outside); on a
  // surface it points to the front side, so that a hit on the back of a light is recognised.
  Vec3 Ng;
  Vec3 N;                // unit shading normal: surfaces, on the front side; curves, Ng
  Vec3 tangent;          // curves: unit tangent, root to tip; surfaces: zero
  float width = 0;       // curves: diameter at the hit
  GeometryRef geometry;  // object, and for curves the curve's index within its request
  float v = 0;           // curves: position along the whole curve in [0, 1]
  Color Cs, Os;          // at the hit: the primitive variables, or the attributes' colours
};

class RayQuery {
 public:
  virtual ~RayQuery() = default;
  // The fraction of light that passes along each ray over (0, tMax): 1 when nothing is in the
  // way, 0 when something opaque is, and the product of (1 - Os) of every semi-transparent
  // hair it crosses otherwise (0 once that is negligible, below about 1e-4). Rays are
  // independent; implementations batch them.
  virtual void transmittance(std::span<const Ray> rays, std::span<Color> out) const = 0;
  // The closest hit of each ray over (0, tMax), semi-transparent geometry included.
  virtual void intersect(std::span<const Ray> rays, std::span<RayHit> out) const = 0;
};

}  // namespace shading
