#include "reyes/grid.h"

namespace reyes {
shading::Vec2 ShadingGrid::vertexParam(int i, int j) const {
  return {shading::lerp(static_cast<float>(i) / nu, range.u0, range.u1),
          shading::lerp(static_cast<float>(j) / nv, range.v0, range.v1)};
}

void ShadingGrid::resize(size_t count) {
  P.resize(count);
  Cs.resize(count);
  Os.resize(count);
  if (kind == GridKind::CurveStrip) {
    T.resize(count);
    side.resize(count);
    width.resize(count);
    strandId.resize(count);
  } else {
    N.resize(count);
  }
}

Bound3 ShadingGrid::bound() const {
  Bound3 b;
  for (size_t i = 0; i < P.size(); ++i) {
    if (kind == GridKind::CurveStrip) {
      const Vec3 half = side[i] * (0.5f * width[i]);
      b.extend(P[i] + half);
      b.extend(P[i] - half);
    } else {
      b.extend(P[i]);
    }
  }
  return b;
}

}  // namespace reyes

namespace reyes {
namespace {

RasterVertex projectVertex(const Camera& camera, Vec3 p, bool shadingFinite) {
  using Status = RasterVertex::Status;
  if (!shading::isFinite(p) || !shadingFinite) return {0, 0, 0, Status::NonFinite};
  // Depth clipping is the hider's, per sample; only what cannot be projected is clipped here.
  if (camera.projection == ProjectionType::Perspective && !(p.z > camera.eyePlane()))
    return {0, 0, 0, Status::Clipped};
  const Vec3 r = camera.cameraToRaster(p);
  if (!shading::isFinite(r)) return {0, 0, 0, Status::NonFinite};
  return {r.x, r.y, r.z, Status::Ok};
}

}  // namespace

void projectToRaster(const Camera& camera, const ShadingGrid& grid,
                     std::vector<RasterVertex>& out) {
  const size_t points = grid.pointCount();
  out.resize(grid.rasterVertexCount());
  for (size_t i = 0; i < points; ++i) {
    const bool ok = grid.Ci[i].isFinite() && grid.Oi[i].isFinite();
    if (grid.kind == GridKind::CurveStrip) {
      // The same expression as ShadingGrid::bound(), so the bound contains these corners exactly.
      const Vec3 half = grid.side[i] * (0.5f * grid.width[i]);
      out[2 * i] = projectVertex(camera, grid.P[i] - half, ok);
      out[2 * i + 1] = projectVertex(camera, grid.P[i] + half, ok);
    } else {
      out[i] = projectVertex(camera, grid.P[i], ok);
    }
  }
}

}  // namespace reyes
