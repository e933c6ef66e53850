// Primitive variables as primitives receive them from the RIB layer.
#pragma once

#include <span>

#include "reyes/rib/declarations.h"

namespace reyes {

using PrimvarClass = rib::StorageClass;

// `values` holds the components of every item (3 floats per point, normal or colour, 1 per
// width).
struct PrimvarInput {
  PrimvarClass storage = PrimvarClass::Varying;
  std::span<const float> values;
};

}  // namespace reyes
