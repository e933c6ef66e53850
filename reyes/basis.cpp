#include "reyes/basis.h"

#include "reyes/rib/basis.h"

namespace reyes {
namespace {

using Matrix = std::array<float, 16>;

// Inverse of the Bezier basis matrix: maps power coefficients [a b c d] (a t^3 + ...) to Bezier
// control points.
constexpr Matrix kInverseBezier{0, 0, 0, 1, 0, 0, 1 / 3.f, 1, 0, 1 / 3.f, 2 / 3.f, 1, 1, 1, 1, 1};

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        r[i * 4 + j] += a[i * 4 + k] * b[k * 4 + j];
  return r;
}

// RiBasis steps of the standard bases (RISpec 3.2, 4.1.4).
int standardStep(std::string_view name) {
  if (name == "b-spline" || name == "catmull-rom") return 1;
  if (name == "hermite") return 2;
  if (name == "power") return 4;
  return 3;
}

}  // namespace

CurveBasis CurveBasis::bezier() {
  return *named("bezier");
}

std::optional<CurveBasis> CurveBasis::named(std::string_view name) {
  const std::optional<rib::Basis> basis = rib::standardBasis(name);
  if (!basis) return std::nullopt;
  return CurveBasis{basis->matrix, standardStep(name)};
}

std::array<float, 16> CurveBasis::toBezier() const {
  return multiply(kInverseBezier, matrix);
}

}  // namespace reyes
