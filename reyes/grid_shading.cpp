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

void shadeMatte(ShadingGrid& g, const Camera& camera, float kd) {
  for (size_t i = 0; i < g.pointCount(); ++i) {
    // Two-sided: the headlight is at the eye, so |N.V| is the cosine on the visible side.
    const float cosTheta = std::abs(dot(g.N[i], camera.toViewer(g.P[i])));
    g.Ci[i] = g.Cs[i] * (kd * shading::kInvPi * kHeadlightIrradiance * cosTheta);
  }
}

void shadeHair(ShadingGrid& g, const Camera& camera, const hair::HairBsdf& bsdf) {
  for (size_t i = 0; i < g.pointCount(); ++i) {
    const Vec3 toViewer = camera.toViewer(g.P[i]);
    const Frame frame = Frame::forFibre(g.T[i], toViewer);
    const Vec3 wo = frame.toLocal(toViewer);
    const hair::HairPoint point = bsdf.prepare(wo, g.Cs[i], g.strandId[i]);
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
