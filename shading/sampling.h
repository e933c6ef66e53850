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

// Cosine-weighted direction about +x (Malley's method on a concentric disc); density
// cos(theta) / pi.
inline Vec3 sampleCosineHemisphereX(Vec2 u) {
  const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
  if (a == 0 && b == 0) return {1, 0, 0};
  float r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = (kPi / 4) * (b / a);
  } else {
    r = b;
    phi = kPi / 2 - (kPi / 4) * (a / b);
  }
  const float y = r * std::cos(phi), z = r * std::sin(phi);
  return {safeSqrt(1.0f - y * y - z * z), y, z};
}

// Power heuristic (beta = 2) weight of a sample drawn with density pdfA, when pdfB is the
// density of the other strategy with equal sample counts.
inline float powerHeuristic(float pdfA, float pdfB) {
  const float a = pdfA * pdfA, b = pdfB * pdfB;
  return a + b > 0 ? a / (a + b) : 0.0f;
}

}  // namespace shading
