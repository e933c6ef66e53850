// Cubic Bezier segments: evaluation by de Casteljau's algorithm and the control points of a
// sub-range by blossoming (as in pbrt-v4's curves). Templated over the value type so that
// positions, normals, colours and widths share one implementation.
#pragma once

#include <array>

#include "shading/vecmath.h"

namespace reyes::bezier {

template <typename T>
using Cubic = std::array<T, 4>;

// (1 - t) a + t b: exactly a at t = 0 and exactly b at t = 1, which keeps segment ends, and so
// the ends of adjacent pieces of a curve, bit-identical.
template <typename T>
T lerp(float t, const T& a, const T& b) {
  return a * (1 - t) + b * t;
}

// The value at t in [0, 1].
template <typename T>
T evaluate(const Cubic<T>& b, float t) {
  const T a0 = lerp(t, b[0], b[1]), a1 = lerp(t, b[1], b[2]), a2 = lerp(t, b[2], b[3]);
  return lerp(t, lerp(t, a0, a1), lerp(t, a1, a2));
}

// The value at t and the derivative d/dt, from the same de Casteljau pyramid.
template <typename T>
T evaluate(const Cubic<T>& b, float t, T& derivative) {
  const T a0 = lerp(t, b[0], b[1]), a1 = lerp(t, b[1], b[2]), a2 = lerp(t, b[2], b[3]);
  const T c0 = lerp(t, a0, a1), c1 = lerp(t, a1, a2);
  derivative = (c1 - c0) * 3.f;
  return lerp(t, c0, c1);
}

// The blossom f(t0, t1, t2) of the cubic: f(t, t, t) is the curve, and the control points of
// the piece over [a, b] are f(a,a,a), f(a,a,b), f(a,b,b), f(b,b,b).
template <typename T>
T blossom(const Cubic<T>& b, float t0, float t1, float t2) {
  const T a0 = lerp(t0, b[0], b[1]), a1 = lerp(t0, b[1], b[2]), a2 = lerp(t0, b[2], b[3]);
  const T c0 = lerp(t1, a0, a1), c1 = lerp(t1, a1, a2);
  return lerp(t2, c0, c1);
}

// The control points of the same cubic restricted to [t0, t1], reparametrised to [0, 1].
template <typename T>
Cubic<T> subSegment(const Cubic<T>& b, float t0, float t1) {
  return {blossom(b, t0, t0, t0), blossom(b, t0, t0, t1), blossom(b, t0, t1, t1),
          blossom(b, t1, t1, t1)};
}

}  // namespace reyes::bezier
