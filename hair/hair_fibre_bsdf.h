// The hair BSDF at one point of a fibre, in world space: the shading library's view of it.
// Construction is tier 2 (the fibre frame and HairPoint, once per shading point); eval and
// sample are tier 3 and reuse them for every light and BSDF sample of the point.
#pragma once

#include <cstdint>

#include "hair/hair_bsdf.h"
#include "shading/bsdf.h"
#include "shading/frame.h"

namespace hair {

class HairFibreBsdf final : public shading::Bsdf {
 public:
  // `tangent` and `wo` are unit world-space vectors: the fibre direction (root to tip) and the
  // direction to the viewer; `cs` is the point's colour and `strandId` its strand.
  HairFibreBsdf(const HairBsdf& bsdf, Vec3 tangent, Vec3 wo, Color cs, uint32_t strandId)
      : bsdf_(&bsdf),
        frame_(shading::Frame::forFibre(tangent, wo)),
        point_(bsdf.prepare(frame_.toLocal(wo), cs, strandId)) {}

  shading::Scattering eval(Vec3 wi) const override {
    const Vec3 local = frame_.toLocal(wi);
    const BsdfValue v = bsdf_->eval(point_, local);
    return {v.f * cosTheta(local), v.pdf};
  }

  shading::ScatteringSample sample(float uLobe, Vec2 u) const override {
    const HairBsdfSample s = bsdf_->sample(point_, uLobe, u);
    if (!(s.pdf > 0)) return {};
    return {frame_.fromLocal(s.wi), s.f * cosTheta(s.wi), s.pdf};
  }

  const HairPoint& point() const { return point_; }
  const shading::Frame& frame() const { return frame_; }

 private:
  // The cosine of the angle between a local direction and the fibre's normal plane.
  static float cosTheta(Vec3 local) { return shading::safeSqrt(1.0f - local.x * local.x); }

  const HairBsdf* bsdf_;
  shading::Frame frame_;
  HairPoint point_;
};

}  // namespace hair
