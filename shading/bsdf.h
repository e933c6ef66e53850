// Vocabulary shared by every BSDF of the shading library, and the interface lighting sees a
// BSDF through.
#pragma once

#include <span>

#include "shading/color.h"
#include "shading/vecmath.h"

namespace shading {

// How a BSDF draws incident directions: from densities shaped like its lobes, or uniformly over
// the sphere (the baseline that importance sampling is measured against).
enum class BsdfSampling { Importance, Uniform };

// The value and sampling density of a BSDF for one pair of directions. `f` excludes the cosine
// factor; `pdf` is per unit solid angle.
struct BsdfValue {
  Color f;
  float pdf = 0;
};

// What lighting needs of a BSDF at one shading point: how much of the radiance arriving along wi
// it sends toward the viewer, per unit solid angle. `value` is f times the cosine factor of the
// model (|N.wi| for a surface, cos(theta_i) to the normal plane for a fibre), so that
// L_o = integral of value * L_i dw_i.
struct Scattering {
  Color value;
  float pdf = 0;  // density with which sample() draws wi, per unit solid angle
};

struct ScatteringSample {
  Vec3 wi;  // unit, world space, toward where the light comes from
  Color value;
  float pdf = 0;  // 0: no sample
};

// A BSDF bound to one shading point and viewing direction, in world space. Implementations keep
// the point's constants (frame, per-point terms), computed once and reused by every sample.
class Bsdf {
 public:
  virtual ~Bsdf() = default;
  virtual Scattering eval(Vec3 wi) const = 0;
  // Many directions at once (the light samples of the point); `out` has the length of `wi`.
  virtual void eval(std::span<const Vec3> wi, std::span<Scattering> out) const {
    for (size_t i = 0; i < wi.size(); ++i)
      out[i] = eval(wi[i]);
  }
  // `uLobe` and `u` in [0, 1).
  virtual ScatteringSample sample(float uLobe, Vec2 u) const = 0;
};

}  // namespace shading
