// A host renderer lighting a point of a hair fibre with shading/ and hair/ alone: it answers the
// lighting's ray queries itself (here a scene of one opaque ball), and the library does the
// light and BSDF sampling, MIS and the batched shadow rays. The README's example is the body of
// lightFibre(), verbatim.
#include <cmath>
#include <cstdio>
#include <optional>

#include "hair/hair_bsdf.h"
#include "hair/hair_fibre_bsdf.h"
#include "shading/direct_lighting.h"
#include "shading/lights.h"
#include "shading/ray_query.h"

namespace {

using shading::Color;
using shading::Vec3;

// The host's geometry: an opaque ball. A real renderer would query its own BVH here, batch by
// batch; rays ignore their own geometry (Ray::self) within Ray::selfDistance, which a scene of
// one ball never needs.
class OneBall final : public shading::RayQuery {
 public:
  OneBall(Vec3 center, float radius) : center_(center), radius_(radius) {}

  void transmittance(std::span<const shading::Ray> rays, std::span<Color> out) const override {
    for (size_t i = 0; i < rays.size(); ++i)
      out[i] = Color(hitDistance(rays[i]) ? 0.0f : 1.0f);
  }

  void intersect(std::span<const shading::Ray> rays,
                 std::span<shading::RayHit> out) const override {
    for (size_t i = 0; i < rays.size(); ++i) {
      out[i] = {};
      const std::optional<float> t = hitDistance(rays[i]);
      if (!t) continue;
      shading::RayHit& hit = out[i];
      hit.hit = true;
      hit.t = *t;
      hit.P = rays[i].origin + rays[i].direction * *t;
      hit.Ng = hit.N = shading::normalize(hit.P - center_);
      hit.geometry = {kObject, shading::kAnyElement};
      hit.Cs = hit.Os = Color(1.0f);
    }
  }

 private:
  static constexpr uint32_t kObject = 1;

  std::optional<float> hitDistance(const shading::Ray& ray) const {
    const Vec3 toCenter = center_ - ray.origin;
    const float along = dot(toCenter, ray.direction);
    const float discriminant = along * along - dot(toCenter, toCenter) + radius_ * radius_;
    if (discriminant < 0) return std::nullopt;
    const float root = std::sqrt(discriminant);
    const float t = along - root > 0 ? along - root : along + root;
    if (!(t > 0 && t < ray.tMax)) return std::nullopt;
    return t;
  }

  Vec3 center_;
  float radius_;
};

Color lightFibre(const shading::RayQuery& scene) {
  // Tier 1, once per material, and the lights, once per scene.
  const hair::HairBsdf material;
  const shading::EnvironmentLight sky(shading::Matrix4::identity(), Color(0.5f));
  const shading::DistantLight sun(shading::normalize({0.5f, 0.7f, -0.5f}), Color(3.0f));
  const shading::LightSet lights({&sky, &sun}, /*sceneRadius=*/10);

  // Tier 2, once per shading point: the fibre BSDF from the curve's tangent and the view.
  const Vec3 tangent{0, 1, 0}, toViewer{0, 0, -1};
  const hair::HairFibreBsdf fibre(material, tangent, toViewer, Color(0.6f, 0.4f, 0.2f),
                                  /*strandId=*/42);
  shading::ShadingPoint point;
  point.P = {0, 0, 0};
  point.wo = toViewer;
  point.tangent = tangent;
  point.width = 0.01f;       // its rays ignore the strand until they have left it
  point.geometry = {0, 42};  // object and curve, as the host's ray queries name them
  point.bsdf = &fibre;
  point.lights = &lights;
  point.sampleSeed = 12345;  // the same seed draws the same samples

  // Tier 3: 16 light and 16 BSDF samples, and their shadow rays in one batch through `scene`.
  Color radiance(0.0f);
  shading::LightingStats stats;
  shading::addDirectLighting({&point, 1}, scene, {shading::LightingStrategy::Mis, 16},
                             {&radiance, 1}, stats);
  std::printf("radiance (%g %g %g) from %llu shadow rays\n", radiance.r, radiance.g, radiance.b,
              static_cast<unsigned long long>(stats.shadowRays));
  return radiance;
}

}  // namespace

int main() {
  const OneBall nothing({0, -100, 0}, 1);                  // far below: in no ray's way
  const OneBall ballBeforeSun({1.0f, 1.4f, -1.0f}, 0.6f);  // between the fibre and the sun
  const Color open = lightFibre(nothing), shadowed = lightFibre(ballBeforeSun);

  // With the same samples the shadowed point loses at least the sun's light, which is exact
  // (one sample of a delta light), and still sees the sky.
  const hair::HairBsdf material;
  const hair::HairFibreBsdf fibre(material, {0, 1, 0}, {0, 0, -1}, Color(0.6f, 0.4f, 0.2f), 42);
  const Color sunLight = fibre.eval(shading::normalize({0.5f, 0.7f, -0.5f})).value * Color(3.0f);
  const Color lost = open - shadowed;
  const bool ok = open.isFinite() && shadowed.isFinite() && shadowed.r > 0 &&
                  lost.r >= 0.9999f * sunLight.r && lost.g >= 0.9999f * sunLight.g &&
                  lost.b >= 0.9999f * sunLight.b;
  std::printf("the ball takes (%g %g %g), the sun's share being (%g %g %g): %s\n", lost.r, lost.g,
              lost.b, sunLight.r, sunLight.g, sunLight.b, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
