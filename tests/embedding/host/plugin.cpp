// A plugin's entry point that pulls the BSDF, the lights and the direct-lighting code into the
// shared library, so that linking it proves them position independent.
#include "hair/hair_fibre_bsdf.h"
#include "shading/direct_lighting.h"
#include "shading/lights.h"

namespace {

class NothingInTheWay final : public shading::RayQuery {
 public:
  void transmittance(std::span<const shading::Ray> rays,
                     std::span<shading::Color> out) const override {
    for (size_t i = 0; i < rays.size(); ++i)
      out[i] = shading::Color(1.0f);
  }
  void intersect(std::span<const shading::Ray> rays,
                 std::span<shading::RayHit> out) const override {
    for (size_t i = 0; i < rays.size(); ++i)
      out[i] = {};
  }
};

}  // namespace

extern "C" float hairreyes_host_plugin_radiance() {
  const hair::HairBsdf material;
  const hair::HairFibreBsdf fibre(material, {0, 1, 0}, {0, 0, -1}, shading::Color(0.5f), 7);
  const shading::EnvironmentLight sky(shading::Matrix4::identity(), shading::Color(1.0f));
  const shading::LightSet lights({&sky}, 1);
  shading::ShadingPoint point;
  point.wo = {0, 0, -1};
  point.tangent = {0, 1, 0};
  point.width = 0.01f;
  point.bsdf = &fibre;
  point.lights = &lights;
  shading::Color radiance(0.0f);
  shading::LightingStats stats;
  shading::addDirectLighting({&point, 1}, NothingInTheWay(), {}, {&radiance, 1}, stats);
  return radiance.g;
}
