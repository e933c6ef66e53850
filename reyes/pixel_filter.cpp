#include "reyes/pixel_filter.h"

#include <array>
#include <cmath>
#include <utility>

namespace reyes {
namespace {

constexpr std::array<std::pair<std::string_view, PixelFilter::Kind>, 5> kNames{{
    {"box", PixelFilter::Kind::Box},
    {"triangle", PixelFilter::Kind::Triangle},
    {"gaussian", PixelFilter::Kind::Gaussian},
    {"catmull-rom", PixelFilter::Kind::CatmullRom},
    {"mitchell", PixelFilter::Kind::Mitchell},
}};

// The Mitchell-Netravali cubic with B = C = 1/3 on [-2, 2].
float mitchell1D(float x) {
  constexpr float B = 1.0f / 3, C = 1.0f / 3;
  x = std::abs(x);
  if (x >= 2) return 0;
  if (x < 1)
    return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) / 6;
  return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
          (8 * B + 24 * C)) /
         6;
}

// RiCatmullRomFilter's radial profile, r in [0, 2).
float catmullRomRadial(float r) {
  if (r >= 2) return 0;
  const float r2 = r * r;
  if (r < 1) return 3 * r * r2 - 5 * r2 + 2;
  return -r * r2 + 5 * r2 - 8 * r + 4;
}

bool validWidth(float w) {
  return std::isfinite(w) && w > 0 && w <= PixelFilter::kMaxWidth;
}

}  // namespace

std::optional<PixelFilter::Kind> PixelFilter::kindNamed(std::string_view name) {
  for (const auto& [n, kind] : kNames)
    if (n == name) return kind;
  return std::nullopt;
}

std::string_view PixelFilter::name() const {
  for (const auto& [n, kind] : kNames)
    if (kind == kind_) return n;
  return {};
}

std::optional<PixelFilter> PixelFilter::create(std::string_view name, float xwidth, float ywidth,
                                               std::string* error) {
  const auto fail = [&](std::string message) -> std::optional<PixelFilter> {
    if (error) *error = std::move(message);
    return std::nullopt;
  };
  const std::optional<Kind> kind = kindNamed(name);
  if (!kind)
    return fail("unknown pixel filter \"" + std::string(name) +
                "\" (expected box, triangle, gaussian, catmull-rom or mitchell)");
  if (!validWidth(xwidth) || !validWidth(ywidth))
    return fail("pixel filter widths must be numbers in (0, " +
                std::to_string(static_cast<int>(kMaxWidth)) + "], got " + std::to_string(xwidth) +
                " " + std::to_string(ywidth));
  return PixelFilter(*kind, xwidth, ywidth);
}

int PixelFilter::margin(float radius) {
  return static_cast<int>(std::ceil(radius + 0.5f)) - 1;
}

float PixelFilter::evaluate(float x, float y) const {
  const float rx = radiusX(), ry = radiusY();
  const float ax = std::abs(x), ay = std::abs(y);
  if (ax > rx || ay > ry) return 0;
  switch (kind_) {
    case Kind::Box:
      return 1;
    case Kind::Triangle:
      return (1 - ax / rx) * (1 - ay / ry);
    case Kind::Gaussian: {
      const float u = ax / rx, v = ay / ry;
      return std::exp(-2 * (u * u + v * v));
    }
    case Kind::CatmullRom: {
      const float u = 2 * ax / rx, v = 2 * ay / ry;
      return catmullRomRadial(std::sqrt(u * u + v * v));
    }
    case Kind::Mitchell:
      return mitchell1D(2 * ax / rx) * mitchell1D(2 * ay / ry);
  }
  return 0;
}

}  // namespace reyes
