// Warps from uniform numbers to distributions, each paired with its density.
#pragma once

#include "shading/vecmath.h"

namespace shading {

// Uniform direction on the unit sphere; density 1/(4 pi) per steradian.
inline Vec3 sampleUniformSphere(Vec2 u) {
  const float z = 1.0f - 2.0f * u.x;
  const float r = safeSqrt(1.0f - z * z);
  const float phi = kTwoPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline constexpr float kUniformSpherePdf = 1.0f / (4.0f * kPi);

// Power heuristic (beta = 2) weight of a sample drawn with density pdfA, when pdfB is the
// density of the other strategy with equal sample counts.
inline float powerHeuristic(float pdfA, float pdfB) {
  const float a = pdfA * pdfA, b = pdfB * pdfB;
  return a + b > 0 ? a / (a + b) : 0.0f;
}

}  // namespace shading
