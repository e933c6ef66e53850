// A host renderer using the hair BSDF with only shading/ and hair/ headers (the README example).
#include <cmath>
#include <cstdio>

#include "hair/hair_bsdf.h"
#include "shading/frame.h"

int main() {
  // Tier 1, once per material: parameters as in Surface "hair".
  hair::HairParameters params;
  params.betaR = 5;
  params.Ctrt = shading::Color(0.6f, 0.4f, 0.2f);
  const hair::HairBsdf bsdf(params);

  // Tier 2, once per shading point: the fibre frame from the curve tangent and the view.
  const shading::Vec3 tangent = shading::normalize({0.2f, 1, 0});
  const shading::Vec3 toViewer{0, 0, -1};
  const shading::Frame frame = shading::Frame::forFibre(tangent, toViewer);
  const shading::Color cs(0.5f, 0.3f, 0.1f);
  const hair::HairPoint point = bsdf.prepare(frame.toLocal(toViewer), cs, /*strandId=*/42);

  // Tier 3, per sample: f and pdf toward a light, and a BSDF-sampled direction.
  const shading::Vec3 toLight = shading::normalize({1, 1, -1});
  const shading::BsdfValue light = bsdf.eval(point, frame.toLocal(toLight));
  const hair::HairBsdfSample s = bsdf.sample(point, 0.3f, {0.6f, 0.2f});
  const shading::Vec3 sampledWorld = frame.fromLocal(s.wi);

  std::printf("f = (%g %g %g), pdf = %g\n", light.f.r, light.f.g, light.f.b, light.pdf);
  std::printf("sampled %s lobe: wi = (%g %g %g), weight = (%g %g %g)\n", hair::lobeName(s.lobe),
              sampledWorld.x, sampledWorld.y, sampledWorld.z, s.weight.r, s.weight.g, s.weight.b);
  const bool ok = light.f.isFinite() && light.pdf > 0 && s.pdf > 0 && s.weight.isFinite();
  return ok ? 0 : 1;
}
