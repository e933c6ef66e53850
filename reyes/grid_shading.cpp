#include "reyes/grid_shading.h"

#include <algorithm>
#include <vector>

#include "hair/hair_bsdf.h"
#include "shading/frame.h"

namespace reyes {
namespace {

using shading::Frame;

constexpr float kHeadlightIrradiance = shading::kPi;

void shadeConstant(ShadingGrid& g) {
  for (size_t i = 0; i < g.pointCount(); ++i) g.Ci[i] = g.Cs[i];
}

// The normal a matte shader sees: the surface normal, or for a curve the ribbon's.
Vec3 matteNormal(const ShadingGrid& g, size_t i) {
  if (g.kind == GridKind::Surface) return g.N[i];
  const Vec3 n = cross(g.side[i], g.T[i]);
  const float len = length(n);
  return len > 0 ? n / len : Vec3{0, 0, -1};
}

void shadeMatte(ShadingGrid& g, const Camera& camera, float kd) {
  for (size_t i = 0; i < g.pointCount(); ++i) {
    // Two-sided: the headlight is at the eye, so |N.V| is the cosine on the visible side.
    const float cosTheta = std::abs(dot(matteNormal(g, i), camera.toViewer(g.P[i])));
    g.Ci[i] = g.Cs[i] * (kd * shading::kInvPi * kHeadlightIrradiance * cosTheta);
  }
}

// The fibre direction: a curve's tangent, or on a surface the direction of increasing u (hair
// shading on a surface reads as brushed along its u lines).
Vec3 fibreTangent(const ShadingGrid& g, size_t i) {
  if (g.kind == GridKind::CurveStrip) return g.T[i];
  const size_t row = g.nu + 1, u = i % row;
  const Vec3 d = g.P[u < static_cast<size_t>(g.nu) ? i + 1 : i] - g.P[u > 0 ? i - 1 : i];
  const float len = length(d);
  return len > 0 ? d / len : Vec3{1, 0, 0};
}

void shadeHair(ShadingGrid& g, const Camera& camera, const hair::HairBsdf& bsdf) {
  for (size_t i = 0; i < g.pointCount(); ++i) {
    const Vec3 toViewer = camera.toViewer(g.P[i]);
    const Frame frame = Frame::forFibre(fibreTangent(g, i), toViewer);
    const Vec3 wo = frame.toLocal(toViewer);
    const uint32_t strand = g.kind == GridKind::CurveStrip ? g.strandId[i] : 0;
    const hair::HairPoint point = bsdf.prepare(wo, g.Cs[i], strand);
    const float cosThetaI = point.cosThetaO;  // the headlight sits at the eye: wi = wo
    g.Ci[i] = bsdf.f(point, wo) * (kHeadlightIrradiance * cosThetaI);
  }
}

}  // namespace

void shadeGrid(ShadingGrid& g, const Camera& camera, ShadingStats& stats) {
  const size_t n = g.pointCount();
  g.Ci.assign(n, {});
  g.Oi = g.Os;
  const SurfaceShader& shader = *g.attributes->surface;
  switch (shader.kind) {
    case SurfaceShader::Kind::Constant: shadeConstant(g); break;
    case SurfaceShader::Kind::Matte: shadeMatte(g, camera, shader.Kd); break;
    case SurfaceShader::Kind::Hair: shadeHair(g, camera, *shader.hair); break;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!g.Ci[i].isFinite() || !g.Oi[i].isFinite()) {
      g.Ci[i] = {};
      g.Oi[i] = {};
      ++stats.nonfiniteSamples;
    }
    g.Ci[i] = g.Ci[i] * g.Oi[i];
  }
  stats.shadingPoints += n;
}

}  // namespace reyes
