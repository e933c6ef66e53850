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

// Shirley and Chiu's concentric map of the square onto the unit disc: uniform, and it keeps
// strata compact.
inline Vec2 sampleConcentricDisk(Vec2 u) {
  const float a = 2 * u.x - 1, b = 2 * u.y - 1;
  if (a == 0 && b == 0) return {};
  if (std::abs(a) > std::abs(b)) {
    const float phi = (kPi / 4) * (b / a);
    return {a * std::cos(phi), a * std::sin(phi)};
  }
  const float phi = kPi / 2 - (kPi / 4) * (a / b);
  return {b * std::cos(phi), b * std::sin(phi)};
}

// Cosine-weighted direction about +x (Malley's method: the disc lifted onto the hemisphere);
// density cos(theta) / pi.
inline Vec3 sampleCosineHemisphereX(Vec2 u) {
  const Vec2 d = sampleConcentricDisk(u);
  return {safeSqrt(1.0f - d.x * d.x - d.y * d.y), d.x, d.y};
}

// Power heuristic (beta = 2) weight of a sample drawn with density pdfA, when pdfB is the
// density of the other strategy with equal sample counts.
inline float powerHeuristic(float pdfA, float pdfB) {
  const float a = pdfA * pdfA, b = pdfB * pdfB;
  return a + b > 0 ? a / (a + b) : 0.0f;
}

}  // namespace shading
