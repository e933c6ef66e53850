#include "reyes/rib/basis.h"

#include <utility>

namespace reyes::rib {

namespace {

constexpr float sixth = 1.0f / 6.0f;

const std::pair<std::string_view, Matrix> standardBases[] = {
    {"bezier", {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0}},
    {"b-spline",
     {-sixth, 3 * sixth, -3 * sixth, sixth, 3 * sixth, -6 * sixth, 3 * sixth, 0, -3 * sixth, 0,
      3 * sixth, 0, sixth, 4 * sixth, sixth, 0}},
    {"catmull-rom", {-0.5f, 1.5f, -1.5f, 0.5f, 1, -2.5f, 2, -0.5f, -0.5f, 0, 0.5f, 0, 0, 1, 0, 0}},
    {"hermite", {2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0}},
    {"power", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}},
};

}  // namespace

std::optional<Basis> standardBasis(std::string_view name) {
  for (const auto& [basisName, matrix] : standardBases)
    if (basisName == name) return Basis{std::string(basisName), matrix};
  return std::nullopt;
}

}  // namespace reyes::rib
