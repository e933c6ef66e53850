#include "reyes/parametric_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "reyes/ray_scene.h"

namespace reyes {
namespace {

// Iso-lines are sampled at this many intervals to estimate a patch's size. Four chords of a
// quarter circle each underestimate its length by 10%, and splitting makes pieces flatter fast.
constexpr int kEstimateIntervals = 4;
// Shading rates below this are treated as this: a grid must not need unbounded memory.
constexpr float kMinShadingRate = 1e-4f;
// No grid is diced finer than this along either direction, whatever it is asked.
constexpr float kMaxDiceCount = 1 << 20;
// Relative offset toward the middle of the range at which a degenerate normal is re-evaluated.
constexpr float kNormalNudge = 1e-3f;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

// True when dPdu x dPdv gives no direction: a vanishing derivative (a pole, a collapsed edge)
// or parallel ones. Relative, so that it does not depend on the scene's scale.
bool degenerate(Vec3 n, Vec3 dPdu, Vec3 dPdv) {
  return !(length(n) > 1e-6f * length(dPdu) * length(dPdv));
}

struct IsoLengths {
  float u = 0, v = 0;
};

// The longest polyline along u and along v through a grid of samples of the range, after
// mapping each point by `map`; infinite when a mapped point is not finite.
template <typename Map>
IsoLengths isoLengths(const ParametricSurface& surface, int patch, const ParamRange& r, Map map) {
  constexpr int n = kEstimateIntervals;
  std::array<Vec3, (n + 1) * (n + 1)> p;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float u = shading::lerp(static_cast<float>(i) / n, r.u0, r.u1);
      const float v = shading::lerp(static_cast<float>(j) / n, r.v0, r.v1);
      p[j * (n + 1) + i] = map(surface.evaluate(patch, u, v).P);
      if (!shading::isFinite(p[j * (n + 1) + i])) return {kInfinity, kInfinity};
    }
  // In double: squared in float, the distances of points 1e19 apart would overflow, and
  // splitting would no longer know which way the piece is long.
  const auto distance = [](Vec3 a, Vec3 b) {
    const double x = double{a.x} - b.x, y = double{a.y} - b.y, z = double{a.z} - b.z;
    return std::sqrt(x * x + y * y + z * z);
  };
  double longestU = 0, longestV = 0;
  for (int j = 0; j <= n; ++j) {
    double alongU = 0, alongV = 0;
    for (int i = 0; i < n; ++i) {
      alongU += distance(p[j * (n + 1) + i + 1], p[j * (n + 1) + i]);
      alongV += distance(p[(i + 1) * (n + 1) + j], p[i * (n + 1) + j]);
    }
    longestU = std::max(longestU, alongU);
    longestV = std::max(longestV, alongV);
  }
  return {static_cast<float>(longestU), static_cast<float>(longestV)};
}

int diceCount(float length, float step) {
  return static_cast<int>(std::clamp(std::ceil(length / step), 1.f, kMaxDiceCount));
}

}  // namespace

SurfacePatch::SurfacePatch(std::shared_ptr<const ParametricSurface> surface, int patch,
                           ParamRange range, std::shared_ptr<const Attributes> attributes,
                           uint64_t key)
    : Primitive(std::move(attributes), key),
      surface_(std::move(surface)),
      patch_(patch),
      range_(range),
      bound_(surface_->bound(patch_, overlappingRange())) {}

std::optional<DiceResolution> SurfacePatch::diceResolution(const Camera& camera) const {
  const IsoLengths raster = isoLengths(*surface_, patch_, range_, [&](Vec3 p) {
    const Vec3 r = camera.cameraToRaster(p);
    return Vec3{r.x, r.y, 0};
  });
  if (!std::isfinite(raster.u) || !std::isfinite(raster.v)) return std::nullopt;
  const float rate = attributes()->shadingRate;
  // Micropolygon edges of at most sqrt(rate) pixels make micropolygons of at most `rate` pixels.
  const float step = std::sqrt(rate >= kMinShadingRate ? rate : kMinShadingRate);
  return DiceResolution{diceCount(raster.u, step), diceCount(raster.v, step)};
}

bool SurfacePatch::diceable(const DiceContext& ctx) const {
  // A range too small to halve in floating point along either axis is diced as it is, so
  // splitting always ends: halving the other axis alone would multiply the pieces without
  // making them diceable (a sliver at a triangle's collapsed corner, its v range at float
  // resolution, was split along u until memory ran out).
  if (!canHalve(range_.u0, range_.u1) || !canHalve(range_.v0, range_.v1)) return true;
  const std::optional<DiceResolution> res = diceResolution(ctx.camera);
  return res && static_cast<int64_t>(res->nu) * res->nv <= ctx.gridSize;
}

void SurfacePatch::split(std::vector<std::unique_ptr<Primitive>>& out) const {
  // The split has no camera, so it compares camera-space lengths: under perspective their
  // ratio is close to that of the raster lengths that diceable() measures.
  const IsoLengths extent = isoLengths(*surface_, patch_, range_, [](Vec3 p) { return p; });
  const bool alongU =
      canHalve(range_.u0, range_.u1) && (extent.u >= extent.v || !canHalve(range_.v0, range_.v1));
  ParamRange first = range_, second = range_;
  if (alongU) {
    first.u1 = second.u0 = 0.5f * (range_.u0 + range_.u1);
  } else {
    first.v1 = second.v0 = 0.5f * (range_.v0 + range_.v1);
  }
  out.push_back(
      std::make_unique<SurfacePatch>(surface_, patch_, first, attributes(), childKey(key(), 0)));
  out.push_back(
      std::make_unique<SurfacePatch>(surface_, patch_, second, attributes(), childKey(key(), 1)));
}

ParamRange SurfacePatch::overlappingRange() const {
  // Neighbouring pieces of a split patch are diced at their own rates, so a shared edge has
  // vertices on the surface on one side (T-junctions) and chords on the other, leaving pinholes
  // where the iso-lines curve. Edges inside the patch reach 1/64 of the piece over the seam (a
  // quarter micropolygon of a 16 x 16 grid; the gaps are far narrower), and so do the patch's
  // own edges where the surface goes on in a patch diced on its own (ParametricSurface::
  // continuesPast); other patch boundaries stay where they are. The bound covers the overlap.
  constexpr float kOverlap = 1.0f / 64;
  ParamRange r = range_;
  if (surface_->isolinesAreStraight()) return r;
  const float du = kOverlap * (range_.u1 - range_.u0), dv = kOverlap * (range_.v1 - range_.v0);
  using Edge = ParametricSurface::Edge;
  const auto limit = [&](Edge edge, float boundary, float reach) {
    return surface_->continuesPast(patch_, edge) ? boundary + reach : boundary;
  };
  r.u0 = std::max(limit(Edge::U0, 0, -du), r.u0 - du);
  r.u1 = std::min(limit(Edge::U1, 1, du), r.u1 + du);
  r.v0 = std::max(limit(Edge::V0, 0, -dv), r.v0 - dv);
  r.v1 = std::min(limit(Edge::V1, 1, dv), r.v1 + dv);
  return r;
}

std::unique_ptr<ShadingGrid> SurfacePatch::dice(const DiceContext& ctx) const {
  // Asked to dice a piece that is not diceable, still bound the grid's size: both rates scale
  // down alike until nu nv is at most the grid size.
  const int maxCount = std::max(ctx.gridSize, 1);
  const DiceResolution res = diceResolution(ctx.camera).value_or(DiceResolution{});
  const double scale = std::min(
      1.0, std::sqrt(maxCount / (static_cast<double>(res.nu) * static_cast<double>(res.nv))));
  const int nu = std::clamp(static_cast<int>(res.nu * scale), 1, maxCount);
  const int nv = std::clamp(static_cast<int>(res.nv * scale), 1, maxCount / nu);

  auto grid = std::make_unique<ShadingGrid>();
  grid->kind = GridKind::Surface;
  grid->nu = nu;
  grid->nv = nv;
  grid->attributes = attributes();
  grid->key = key();
  grid->source = surface_.get();
  grid->patch = patch_;
  grid->range = overlappingRange();
  grid->ownRange = range_;
  grid->resize(static_cast<size_t>(nu + 1) * (nv + 1));
  const Attributes& attrs = *attributes();
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const auto [u, v] = grid->vertexParam(i, j);
      const SurfacePoint s = surface_->evaluate(patch_, u, v);
      const size_t k = static_cast<size_t>(j) * (nu + 1) + i;
      grid->P[k] = s.P;
      grid->N[k] = frontNormal(*surface_, patch_, range_, s, u, v, attrs.reverseOrientation);
      grid->Cs[k] = s.Cs;
      grid->Os[k] = s.Os;
    }
  return grid;
}

void SurfacePatch::addToRayScene(RaySceneBuilder& builder) const {
  builder.addPatch(surface_, patch_, range_, attributes());
}

Vec3 frontNormal(const ParametricSurface& surface, int patch, const ParamRange& range,
                 const SurfacePoint& s, float u, float v, bool reverseOrientation) {
  Vec3 ng = cross(s.dPdu, s.dPdv);
  if (degenerate(ng, s.dPdu, s.dPdv)) {
    // At a pole or a collapsed edge the normal is the limit of those nearby: take it a little
    // way toward the middle of the range.
    const float un = shading::lerp(kNormalNudge, u, 0.5f * (range.u0 + range.u1));
    const float vn = shading::lerp(kNormalNudge, v, 0.5f * (range.v0 + range.v1));
    const SurfacePoint nearby = surface.evaluate(patch, un, vn);
    ng = cross(nearby.dPdu, nearby.dPdv);
    // A surface of zero area: any unit vector will do.
    if (degenerate(ng, nearby.dPdu, nearby.dPdv)) ng = {0, 0, -1};
  }
  ng = normalize(ng);
  if (frontIsReversed(surface, reverseOrientation)) ng = -ng;
  const float nLength = length(s.N);
  if (!(nLength > 0) || !std::isfinite(nLength)) return ng;
  // A shading normal from the user still points to the geometric front side.
  const Vec3 n = s.N / nLength;
  return dot(n, ng) < 0 ? -n : n;
}

std::vector<std::unique_ptr<Primitive>> makePatchPrimitives(
    const std::shared_ptr<const ParametricSurface>& surface,
    const std::shared_ptr<const Attributes>& attributes, uint64_t key) {
  std::vector<std::unique_ptr<Primitive>> primitives;
  const int count = surface->patchCount();
  primitives.reserve(count);
  for (int i = 0; i < count; ++i) {
    const uint64_t patchKey = count == 1 ? key : Primitive::childKey(key, i);
    primitives.push_back(
        std::make_unique<SurfacePatch>(surface, i, ParamRange{}, attributes, patchKey));
  }
  return primitives;
}

}  // namespace reyes
