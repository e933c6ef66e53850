// Cubic bases of RiBasis. A segment is P(t) = [t^3 t^2 t 1] M [G0 G1 G2 G3]^T for four control
// values G; `step` is how many control points consecutive segments advance.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace reyes {

struct CurveBasis {
  static constexpr int kOrder = 4;  // control values per segment; the largest useful step

  std::array<float, 16> matrix;  // row-major, as written in RIB
  int step = 3;

  static CurveBasis bezier();
  // The standard basis of that name with its RiBasis step:
  // "bezier" 3, "b-spline" 1, "catmull-rom" 1, "hermite" 2 or "power" 4.
  static std::optional<CurveBasis> named(std::string_view name);

  // The 4x4 matrix that maps this basis's control values of one segment to the Bezier control
  // points of the same cubic: B = toBezier() * G.
  std::array<float, 16> toBezier() const;
};

}  // namespace reyes
