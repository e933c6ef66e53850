// Axis-aligned bounds in 3D (camera space) and 2D (raster space).
#pragma once

#include <algorithm>
#include <limits>

#include "shading/vecmath.h"

namespace reyes {

using shading::Vec3;

struct Bound3 {
  Vec3 lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
          std::numeric_limits<float>::infinity()};
  Vec3 hi{-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
          -std::numeric_limits<float>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void extend(Vec3 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  void extend(const Bound3& b) {
    if (b.empty()) return;
    extend(b.lo);
    extend(b.hi);
  }
  void grow(float d) {
    lo = lo - Vec3{d, d, d};
    hi = hi + Vec3{d, d, d};
  }
};

struct Bound2 {
  float x0 = std::numeric_limits<float>::infinity(), y0 = std::numeric_limits<float>::infinity();
  float x1 = -std::numeric_limits<float>::infinity(), y1 = -std::numeric_limits<float>::infinity();

  bool empty() const { return x0 > x1 || y0 > y1; }
  void extend(float x, float y) {
    x0 = std::min(x0, x), y0 = std::min(y0, y);
    x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  bool overlaps(const Bound2& b) const {
    return !(b.x0 > x1 || b.x1 < x0 || b.y0 > y1 || b.y1 < y0);
  }
};

}  // namespace reyes
