// A triangle as seen from a point: its solid angle, and directions drawn uniformly within it
// (Arvo, "Stratified sampling of spherical triangles", SIGGRAPH 1995). Sampling a light by
// solid angle rather than by area gives every direction toward it the same density, where area
// sampling's density grows with distance squared over the cosine at the light and is far from
// uniform for a light close to the point.
#pragma once

#include <array>

#include "shading/vecmath.h"

namespace shading {

class SphericalTriangle {
 public:
  // Triangle v0 v1 v2 seen from p; the computation runs in double precision, so that the
  // solid angle and the warp agree closely even for small and distant triangles. What the warp
  // needs beyond the solid angle is computed here too, once for all samples from p.
  SphericalTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2);
  // A placeholder to assign to, left uninitialised so that arrays of them cost nothing to make.
  SphericalTriangle() = default;

  // In steradians, in [0, 2 pi): 0 when p lies in the triangle's plane (or on it). Van
  // Oosterom and Strackee's formula, accurate for small triangles too.
  double solidAngle() const { return solidAngle_; }

  // A unit direction from p through the triangle, with density 1 / solidAngle(); u in [0, 1)^2.
  // The warp is continuous, so stratified numbers stay stratified.
  Vec3 sample(Vec2 u) const;

 private:
  using Direction = std::array<double, 3>;
  Direction a_, b_;  // unit vectors from p to the first two vertices
  double solidAngle_;
  // The angle alpha at vertex a (cosine and sine; sine 0 for a degenerate triangle), the cosine
  // of the arc from a to b, and the unit vector along the part of c (toward the third vertex)
  // perpendicular to a: all the warp needs of c.
  double cosAlpha_, sinAlpha_, cosC_;
  Direction cPerpendicular_;
};

// The solid angle of triangle v0 v1 v2 seen from p, exactly as SphericalTriangle gives it,
// without the constants of its warp: for a density, where nothing is sampled.
double solidAngleOfTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2);

}  // namespace shading
