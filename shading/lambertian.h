// The matte surface (interface.md: Surface "matte"): Lambertian reflection Kd Cs / pi on the side
// the viewer is on. Importance sampling draws cosine-weighted directions; uniform sampling the
// whole sphere, like the hair baseline, so that both strategies run over every material.
#pragma once

#include "shading/bsdf.h"
#include "shading/frame.h"
#include "shading/sampling.h"

namespace shading {

class LambertianBsdf final : public Bsdf {
 public:
  LambertianBsdf() = default;
  // `n` is the unit surface normal (either side), `wo` the unit direction to the viewer.
  LambertianBsdf(Vec3 n, Vec3 wo, Color albedo, BsdfSampling sampling)
      : frame_(Frame::fromX(dot(n, wo) < 0 ? -n : n)), albedo_(albedo), sampling_(sampling) {}

  Scattering eval(Vec3 wi) const override {
    const float cosTheta = dot(wi, frame_.x);
    if (!(cosTheta > 0)) return {Color{}, pdf(cosTheta)};
    return {albedo_ * (cosTheta * kInvPi), pdf(cosTheta)};
  }

  ScatteringSample sample(float, Vec2 u) const override {
    const Vec3 local =
        sampling_ == BsdfSampling::Importance ? sampleCosineHemisphereX(u) : sampleUniformSphere(u);
    const Vec3 wi = frame_.fromLocal(local);
    const Scattering s = eval(wi);
    return {wi, s.value, s.pdf};
  }

 private:
  float pdf(float cosTheta) const {
    if (sampling_ == BsdfSampling::Uniform) return kUniformSpherePdf;
    return cosTheta > 0 ? cosTheta * kInvPi : 0.0f;
  }

  Frame frame_;  // x along the normal on the viewer's side
  Color albedo_;
  BsdfSampling sampling_ = BsdfSampling::Importance;
};

}  // namespace shading
