// Spline bases for Basis and cubic Curves (RISpec 3.2, section 4.1.4).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "reyes/rib/ri_types.h"

namespace reyes::rib {

struct Basis {
  std::string name;  // "bezier", "b-spline", "catmull-rom", "hermite", "power"; empty if given
                     // as a matrix
  Matrix matrix;     // row-major, as in ri.h's RiBezierBasis etc.
};

// The basis of a standard name, or nullopt.
std::optional<Basis> standardBasis(std::string_view name);

}  // namespace reyes::rib
