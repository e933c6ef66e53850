// Small vector maths shared by the shading library and everything built on it.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shading {

inline constexpr float kPi = std::numbers::pi_v<float>;
inline constexpr float kTwoPi = 2.0f * kPi;
inline constexpr float kInvPi = 1.0f / kPi;

constexpr float radians(float degrees) {
  return degrees * (kPi / 180.0f);
}
constexpr float degrees(float radians) {
  return radians * (180.0f / kPi);
}

// asin/acos/sqrt that tolerate arguments a rounding error outside their domain.
inline float safeAsin(float x) {
  return std::asin(std::clamp(x, -1.0f, 1.0f));
}
inline float safeAcos(float x) {
  return std::acos(std::clamp(x, -1.0f, 1.0f));
}
inline float safeSqrt(float x) {
  return std::sqrt(std::max(x, 0.0f));
}

// Wraps an angle to (-pi, pi]. Differences of two wrapped angles take the fast path.
inline float wrapAngle(float a) {
  if (a > kPi && a <= 3 * kPi) return a - kTwoPi;
  if (a <= -kPi && a > -3 * kPi) a += kTwoPi;
  if (a > -kPi && a <= kPi) return a;
  a = std::remainder(a, kTwoPi);
  return a <= -kPi ? a + kTwoPi : a;
}

struct Vec2 {
  float x = 0, y = 0;
};

// (1 - t) a + t b: exactly a at t = 0 and exactly b at t = 1, so that pieces of a surface that
// share a parameter edge evaluate the same points there.
constexpr float lerp(float t, float a, float b) {
  return (1 - t) * a + t * b;
}

struct Vec3 {
  float x = 0, y = 0, z = 0;

  constexpr Vec3 operator+(Vec3 b) const { return {x + b.x, y + b.y, z + b.z}; }
  constexpr Vec3 operator-(Vec3 b) const { return {x - b.x, y - b.y, z - b.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3& operator+=(Vec3 b) { return *this = *this + b; }
  constexpr bool operator==(const Vec3&) const = default;
};

constexpr Vec3 operator*(float s, Vec3 v) {
  return v * s;
}
constexpr float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 v) {
  return std::sqrt(dot(v, v));
}
inline Vec3 normalize(Vec3 v) {
  return v / length(v);
}
inline bool isFinite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace shading
