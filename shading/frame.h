// Orthonormal frames for shading in local coordinates.
#pragma once

#include "shading/vecmath.h"

namespace shading {

// Right-handed orthonormal frame (x, y, z). toLocal/fromLocal change coordinates between world
// space and the frame.
struct Frame {
  Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};

  Vec3 toLocal(Vec3 v) const { return {dot(v, x), dot(v, y), dot(v, z)}; }
  Vec3 fromLocal(Vec3 v) const { return x * v.x + y * v.y + z * v.z; }

  // A frame whose x axis is the unit vector `axis`, with y and z chosen continuously
  // (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
  static Frame fromX(Vec3 axis) {
    const float sign = std::copysign(1.0f, axis.z);
    const float a = -1.0f / (sign + axis.z);
    const float b = axis.x * axis.y * a;
    Frame f;
    f.x = axis;
    f.y = {1.0f + sign * axis.x * axis.x * a, sign * b, -sign * axis.x};
    f.z = {b, sign + axis.y * axis.y * a, -axis.y};
    return f;
  }

  // The fibre frame of a hair: x along the tangent (root to tip) and y toward the viewer's
  // direction projected onto the normal plane, so that the view has azimuth 0. When the view
  // runs along the fibre any normal direction serves.
  static Frame forFibre(Vec3 unitTangent, Vec3 unitToViewer) {
    Vec3 normalPart = unitToViewer - unitTangent * dot(unitToViewer, unitTangent);
    const float len = length(normalPart);
    if (!(len > 1e-6f)) return fromX(unitTangent);
    Frame f;
    f.x = unitTangent;
    f.y = normalPart / len;
    f.z = cross(f.x, f.y);
    return f;
  }
};

}  // namespace shading
