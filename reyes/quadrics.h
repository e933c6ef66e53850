// RiSphere and RiDisk with RISpec 3.2's parametrisation, as parametric surfaces of one patch.
//   Sphere: phi = u * thetamax, theta = lerp(v, asin(zmin / r), asin(zmax / r)),
//           P = r (cos theta cos phi, cos theta sin phi, sin theta): the front is outside.
//   Disk:   phi = u * thetamax, P = ((1 - v) r cos phi, (1 - v) r sin phi, height): the front
//           faces +z.
// Colour and opacity come from the attributes, or from Cs and Os primitive variables.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "reyes/attributes.h"
#include "reyes/parametric_surface.h"
#include "reyes/primvar.h"
#include "shading/transform.h"

namespace reyes {

// Cs and Os of a quadric, 3 floats per element, as RISpec counts them for quadrics: one value
// when constant or uniform, four (at (u, v) = (0, 0), (1, 0), (0, 1), (1, 1), interpolated
// bilinearly) when varying, vertex, facevarying or facevertex.
struct QuadricVariables {
  std::optional<PrimvarInput> Cs, Os;
};

// zmin and zmax are clamped to [-|radius|, |radius|] and thetamax to [-360, 360] degrees (with a
// warning). A sphere with no area (radius 0, zmin = zmax, thetamax 0) has no primitives. A
// negative radius, taken literally in the formulas above, turns the sweep by 180 degrees about z
// and keeps the front outside. Non-finite arguments or transform are errors.
SurfaceBuild makeSphere(float radius, float zmin, float zmax, float thetamaxDegrees,
                        const shading::Matrix4& objectToCamera,
                        std::shared_ptr<const Attributes> attributes, uint64_t key,
                        const QuadricVariables& variables = {});

// As makeSphere: thetamax is clamped, a disk of radius 0 or thetamax 0 has no primitives.
SurfaceBuild makeDisk(float height, float radius, float thetamaxDegrees,
                      const shading::Matrix4& objectToCamera,
                      std::shared_ptr<const Attributes> attributes, uint64_t key,
                      const QuadricVariables& variables = {});

}  // namespace reyes
