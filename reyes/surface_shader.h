// The surface shaders of a scene (interface.md, "Surfaces"), bound once per Surface request and
// shared by every grid that uses them.
#pragma once

#include <memory>

#include "hair/hair_bsdf.h"

namespace reyes {

struct SurfaceShader {
  enum class Kind { Constant, Matte, Hair };
  Kind kind = Kind::Matte;
  float Kd = 1;                                // matte
  std::shared_ptr<const hair::HairBsdf> hair;  // tier-1 constants, computed once per material
};

}  // namespace reyes
