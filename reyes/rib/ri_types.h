// The small value types of RenderMan Interface requests.
#pragma once

#include <array>

namespace reyes::rib {

// 16 numbers, row-major, for row vectors (p' = p·M): the translation is in elements 12–14.
using Matrix = std::array<float, 16>;
// xmin xmax ymin ymax zmin zmax.
using Bound = std::array<float, 6>;
// An RGB colour as given to Color and Opacity.
using Color3 = std::array<float, 3>;

}  // namespace reyes::rib
