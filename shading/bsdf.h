// Vocabulary shared by every BSDF of the shading library.
#pragma once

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

}  // namespace shading
