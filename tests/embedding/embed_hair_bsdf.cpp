// A host renderer using the hair BSDF with only shading/ and hair/ headers. The body of main()
// down to the printing is the README's example, verbatim.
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
  const hair::HairPoint point = bsdf.prepare(frame.toLocal(toViewer), {0.5f, 0.3f, 0.1f}, 42);

  // Tier 3, per sample: f and pdf toward a light, and a BSDF-sampled direction.
  const shading::BsdfValue light = bsdf.eval(point, frame.toLocal(shading::normalize({1, 1, -1})));
  const hair::HairBsdfSample s = bsdf.sample(point, 0.3f, {0.6f, 0.2f});
  const shading::Vec3 wiWorld = frame.fromLocal(s.wi);  // s.f, s.pdf, s.weight = f cos / pdf

  std::printf("f = (%g %g %g), pdf = %g\n", light.f.r, light.f.g, light.f.b, light.pdf);
  std::printf("sampled %s lobe: wi = (%g %g %g), weight = (%g %g %g)\n", hair::lobeName(s.lobe),
              wiWorld.x, wiWorld.y, wiWorld.z, s.weight.r, s.weight.g, s.weight.b);
  const bool ok = light.f.isFinite() && light.pdf > 0 && s.pdf > 0 && s.weight.isFinite() &&
                  std::abs(length(wiWorld) - 1) < 1e-5f;
  return ok ? 0 : 1;
}
