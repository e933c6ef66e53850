#include "shading/spherical_triangle.h"

#include <algorithm>
#include <cmath>

namespace shading {
namespace {

using Direction = std::array<double, 3>;

Direction operator+(const Direction& a, const Direction& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Direction operator*(double s, const Direction& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
double dot(const Direction& a, const Direction& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Direction cross(const Direction& a, const Direction& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double length(const Direction& a) {
  return std::sqrt(dot(a, a));
}
// a / |a|, or 0 for a zero vector.
Direction unit(const Direction& a) {
  const double l = length(a);
  return l > 0 ? (1 / l) * a : Direction{};
}
// The unit vector along the part of `a` perpendicular to the unit vector `axis`.
Direction perpendicularUnit(const Direction& a, const Direction& axis) {
  return unit(a + (-dot(a, axis)) * axis);
}

Direction toward(Vec3 p, Vec3 v) {
  return unit({double(v.x) - p.x, double(v.y) - p.y, double(v.z) - p.z});
}

// Van Oosterom and Strackee: tan(omega / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a) for the
// unit vectors a, b, c toward the vertices.
double solidAngleOf(const Direction& a, const Direction& b, const Direction& c) {
  const double triple = std::abs(dot(a, cross(b, c)));
  const double denominator = 1 + dot(a, b) + dot(b, c) + dot(c, a);
  // In the plane (triple = 0) the formula gives 0 beside the triangle and 2 pi on it; a point
  // on the triangle sees no more of it than one beside it does.
  const double omega = triple > 0 ? 2 * std::atan2(triple, denominator) : 0;
  return std::isfinite(omega) ? omega : 0;
}

}  // namespace

double solidAngleOfTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2) {
  return solidAngleOf(toward(p, v0), toward(p, v1), toward(p, v2));
}

SphericalTriangle::SphericalTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2)
    : a_(toward(p, v0)), b_(toward(p, v1)) {
  const Direction c = toward(p, v2);
  solidAngle_ = solidAngleOf(a_, b_, c);
  // The angle alpha at vertex a, between the great circles through a and b and through a and c
  // (the angle between the planes' normals), and the arc length c between a and b.
  const Direction nab = cross(a_, b_), nac = cross(a_, c);
  const double normalisation = std::sqrt(dot(nab, nab) * dot(nac, nac));
  const bool degenerate = !(normalisation > 0);
  cosAlpha_ = degenerate ? 1.0 : std::clamp(dot(nab, nac) / normalisation, -1.0, 1.0);
  sinAlpha_ = degenerate ? 0.0 : length(cross(nab, nac)) / normalisation;
  cosC_ = dot(a_, b_);
  cPerpendicular_ = perpendicularUnit(c, a_);
}

Vec3 SphericalTriangle::sample(Vec2 u) const {
  if (sinAlpha_ == 0) return normalize(Vec3{float(a_[0]), float(a_[1]), float(a_[2])});
  const double cosAlpha = cosAlpha_, sinAlpha = sinAlpha_, cosC = cosC_;

  // The point c' on arc a-c such that triangle a b c' has solid angle u.x * solidAngle().
  // s and t are the sine and cosine of that solid angle minus alpha.
  const double subArea = u.x * solidAngle_;
  const double sinArea = std::sin(subArea), cosArea = std::cos(subArea);
  const double s = sinArea * cosAlpha - cosArea * sinAlpha;
  const double t = cosArea * cosAlpha + sinArea * sinAlpha;
  const double uu = t - cosAlpha, vv = s + sinAlpha * cosC;
  const double denominator = (vv * s + uu * t) * sinAlpha;
  const double q = denominator != 0
                       ? std::clamp(((vv * t - uu * s) * cosAlpha - vv) / denominator, -1.0, 1.0)
                       : 1.0;
  const Direction cPrime = q * a_ + std::sqrt(1 - q * q) * cPerpendicular_;

  // Then a point on arc b-c' whose arc length from b has a uniform cosine: given c', that
  // makes the direction uniform in solid angle over the triangle (Arvo's second step).
  const double z = 1 - u.y * (1 - dot(cPrime, b_));
  const Direction w = z * b_ + std::sqrt(std::max(0.0, 1 - z * z)) * perpendicularUnit(cPrime, b_);
  return normalize(Vec3{float(w[0]), float(w[1]), float(w[2])});
}

}  // namespace shading
