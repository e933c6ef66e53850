// Linear RGB colour, the spectral representation used throughout shading.
#pragma once

#include <algorithm>
#include <cmath>

namespace shading {

struct Color {
  float r = 0, g = 0, b = 0;

  constexpr Color() = default;
  constexpr Color(float r, float g, float b) : r(r), g(g), b(b) {}
  constexpr explicit Color(float v) : r(v), g(v), b(v) {}

  constexpr Color operator+(Color c) const { return {r + c.r, g + c.g, b + c.b}; }
  constexpr Color operator-(Color c) const { return {r - c.r, g - c.g, b - c.b}; }
  constexpr Color operator*(Color c) const { return {r * c.r, g * c.g, b * c.b}; }
  constexpr Color operator*(float s) const { return {r * s, g * s, b * s}; }
  constexpr Color operator/(float s) const { return {r / s, g / s, b / s}; }
  constexpr Color& operator+=(Color c) { return *this = *this + c; }
  constexpr Color& operator*=(float s) { return *this = *this * s; }
  constexpr bool operator==(const Color&) const = default;

  constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
  constexpr float maxComponent() const { return std::max(r, std::max(g, b)); }
  constexpr bool isBlack() const { return r == 0 && g == 0 && b == 0; }
  bool isFinite() const { return std::isfinite(r) && std::isfinite(g) && std::isfinite(b); }
};

constexpr Color operator*(float s, Color c) {
  return c * s;
}

// Rec. 709 luminance of linear RGB.
constexpr float luminance(Color c) {
  return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
}

}  // namespace shading
