#include "reyes/quadrics.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>

namespace reyes {
namespace {

using shading::kPi;
using shading::Matrix4;

constexpr float kMaxThetamaxDegrees = 360;
// Relative slack added to bounds for the rounding of sin, cos and the transform.
constexpr float kBoundSlack = 1e-5f;

// The camera-space bound of an object-space box.
Bound3 transformBound(const Matrix4& m, const Bound3& b) {
  Bound3 result;
  for (int i = 0; i < 8; ++i)
    result.extend(m.transformPoint(
        {i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z}));
  const Vec3 size = result.hi - result.lo;
  const Vec3 far{std::max(std::abs(result.lo.x), std::abs(result.hi.x)),
                 std::max(std::abs(result.lo.y), std::abs(result.hi.y)),
                 std::max(std::abs(result.lo.z), std::abs(result.hi.z))};
  result.grow(kBoundSlack * std::max({size.x, size.y, size.z, far.x, far.y, far.z}));
  return result;
}

// The bound of the points (rho cos phi, rho sin phi, z) for rho in [rho0, rho1] (both >= 0),
// phi between phiA and phiB and z between zA and zB: x and y are linear in rho, so their
// extremes lie at the ends of the rho range and at the ends or axis crossings of the phi range.
Bound3 sectorBound(float rho0, float rho1, float phiA, float phiB, float zA, float zB) {
  const float phi0 = std::min(phiA, phiB), phi1 = std::max(phiA, phiB);
  Bound3 b;
  const auto addAngle = [&](float phi) {
    for (float rho : {rho0, rho1})
      b.extend(Vec3{rho * std::cos(phi), rho * std::sin(phi), zA});
  };
  addAngle(phi0);
  addAngle(phi1);
  const float quarter = kPi / 2;
  for (float k = std::ceil(phi0 / quarter); k * quarter < phi1; ++k)
    addAngle(k * quarter);
  b.lo.z = std::min(zA, zB);
  b.hi.z = std::max(zA, zB);
  return b;
}

// Object-space values of a quadric at (u, v).
struct ObjectPoint {
  Vec3 P, dPdu, dPdv;
};

// The colour and opacity of a quadric, over its one patch.
struct QuadricColours {
  CornerValues<Color> Cs, Os;
};

// What Sphere and Disk share: one patch, evaluated in object space and carried into camera
// space (P by the transform, derivatives as vectors), with its colours.
class Quadric : public ParametricSurface {
 public:
  Quadric(const Matrix4& objectToCamera, float phiMax, QuadricColours colours)
      : ParametricSurface(objectToCamera),
        phiMax_(phiMax),
        objectToCamera_(objectToCamera),
        colours_(std::move(colours)) {}

  int patchCount() const override { return 1; }
  SurfacePoint evaluate(int, float u, float v) const override {
    const ObjectPoint o = evaluateObject(u, v);
    return {objectToCamera_.transformPoint(o.P),
            objectToCamera_.transformVector(o.dPdu),
            objectToCamera_.transformVector(o.dPdv),
            Vec3{},
            colours_.Cs.at(0, u, v),
            colours_.Os.at(0, u, v)};
  }
  Bound3 bound(int, const ParamRange& range) const override {
    return transformBound(objectToCamera_, objectBound(range));
  }

 protected:
  virtual ObjectPoint evaluateObject(float u, float v) const = 0;
  virtual Bound3 objectBound(const ParamRange& range) const = 0;

  // The phi range of a parameter range. A negative radius mirrors every point through the
  // z axis, which is the same as turning phi by pi.
  std::pair<float, float> phiRange(const ParamRange& range, float radius) const {
    const float turn = radius < 0 ? kPi : 0;
    return {range.u0 * phiMax_ + turn, range.u1 * phiMax_ + turn};
  }

  float phiMax_;

 private:
  Matrix4 objectToCamera_;
  QuadricColours colours_;
};

class Sphere final : public Quadric {
 public:
  Sphere(float radius, float thetaMin, float thetaMax, float phiMax, const Matrix4& objectToCamera,
         QuadricColours colours)
      : Quadric(objectToCamera, phiMax, std::move(colours)),
        radius_(radius),
        thetaMin_(thetaMin),
        thetaMax_(thetaMax) {}

 private:
  ObjectPoint evaluateObject(float u, float v) const override {
    const float phi = u * phiMax_, theta = shading::lerp(v, thetaMin_, thetaMax_);
    // Never negative: float(pi/2) lies past the pole, and a negative cosine there would turn
    // dPdu, and so the normal, around.
    const float cosTheta = std::max(std::cos(theta), 0.f), sinTheta = std::sin(theta);
    const float cosPhi = std::cos(phi), sinPhi = std::sin(phi);
    const float r = radius_;
    return {r * Vec3{cosTheta * cosPhi, cosTheta * sinPhi, sinTheta},
            (phiMax_ * r) * Vec3{-cosTheta * sinPhi, cosTheta * cosPhi, 0},
            ((thetaMax_ - thetaMin_) * r) * Vec3{-sinTheta * cosPhi, -sinTheta * sinPhi, cosTheta}};
  }

  Bound3 objectBound(const ParamRange& range) const override {
    const float thetaA = shading::lerp(range.v0, thetaMin_, thetaMax_);
    const float thetaB = shading::lerp(range.v1, thetaMin_, thetaMax_);
    const float lo = std::min(thetaA, thetaB), hi = std::max(thetaA, thetaB);
    // The distance from the axis is largest at the latitude nearest the equator.
    const float r = std::abs(radius_);
    const float rhoMax = r * std::cos(std::clamp(0.f, lo, hi));
    const float rhoMin = r * std::max(std::min(std::cos(lo), std::cos(hi)), 0.f);
    const auto [phiA, phiB] = phiRange(range, radius_);
    return sectorBound(rhoMin, rhoMax, phiA, phiB, radius_ * std::sin(thetaA),
                       radius_ * std::sin(thetaB));
  }

  float radius_, thetaMin_, thetaMax_;
};

class Disk final : public Quadric {
 public:
  Disk(float height, float radius, float phiMax, const Matrix4& objectToCamera,
       QuadricColours colours)
      : Quadric(objectToCamera, phiMax, std::move(colours)), height_(height), radius_(radius) {}

 private:
  ObjectPoint evaluateObject(float u, float v) const override {
    const float phi = u * phiMax_, rho = (1 - v) * radius_;
    const float cosPhi = std::cos(phi), sinPhi = std::sin(phi);
    return {{rho * cosPhi, rho * sinPhi, height_},
            (phiMax_ * rho) * Vec3{-sinPhi, cosPhi, 0},
            -radius_ * Vec3{cosPhi, sinPhi, 0}};
  }

  Bound3 objectBound(const ParamRange& range) const override {
    const float rhoA = std::abs((1 - range.v0) * radius_);
    const float rhoB = std::abs((1 - range.v1) * radius_);
    const auto [phiA, phiB] = phiRange(range, radius_);
    return sectorBound(std::min(rhoA, rhoB), std::max(rhoA, rhoB), phiA, phiB, height_, height_);
  }

  float height_, radius_;
};

// thetamax in radians, clamped to a full turn: more would cover the surface twice.
float sweepAngle(float thetamaxDegrees, std::vector<PrimitiveMessage>& warnings) {
  if (std::abs(thetamaxDegrees) > kMaxThetamaxDegrees) {
    warnings.push_back({"thetamax " + std::to_string(thetamaxDegrees) +
                            " is beyond a full turn: clamped to " +
                            (thetamaxDegrees > 0 ? "360" : "-360"),
                        {}});
    thetamaxDegrees = std::copysign(kMaxThetamaxDegrees, thetamaxDegrees);
  }
  return shading::radians(thetamaxDegrees);
}

constexpr const char* kNonFiniteTransform = "the current transform is not finite";

// One of Cs and Os: the attributes' value unless the request gives its own. Returns an error
// (empty if there is none).
PrimitiveMessage readColour(std::string_view name, const std::optional<PrimvarInput>& input,
                            Color fallback, CornerValues<Color>& out,
                            std::vector<PrimitiveMessage>& warnings) {
  out.constant = fallback;
  if (!input) return {};
  Primvar<Color> values;
  const MeshCounts oneQuad{1, 4, 4};
  PrimitiveMessage error = unpackPrimvar(name, *input, oneQuad, values, warnings);
  if (!error.text.empty()) return error;
  const std::vector<Color>& c = values.values;
  if (c.size() == 1)
    out.constant = c[0];
  else
    out.perPatch = {{c[0], c[1], c[2], c[3]}};
  return {};
}

PrimitiveMessage readColours(const QuadricVariables& variables, const Attributes& attributes,
                             QuadricColours& colours, std::vector<PrimitiveMessage>& warnings) {
  PrimitiveMessage error = readColour("Cs", variables.Cs, attributes.color, colours.Cs, warnings);
  if (error.text.empty())
    error = readColour("Os", variables.Os, attributes.opacity, colours.Os, warnings);
  return error;
}

}  // namespace

SurfaceBuild makeSphere(float radius, float zmin, float zmax, float thetamaxDegrees,
                        const Matrix4& objectToCamera, std::shared_ptr<const Attributes> attributes,
                        uint64_t key, const QuadricVariables& variables) {
  if (!std::isfinite(radius) || !std::isfinite(zmin) || !std::isfinite(zmax) ||
      !std::isfinite(thetamaxDegrees))
    return SurfaceBuild::failure("radius, zmin, zmax and thetamax must be finite");
  if (!objectToCamera.isFinite()) return SurfaceBuild::failure(kNonFiniteTransform);

  SurfaceBuild build;
  QuadricColours colours;
  if (PrimitiveMessage error = readColours(variables, *attributes, colours, build.warnings);
      !error.text.empty())
    return SurfaceBuild::failure(std::move(error));
  const float phiMax = sweepAngle(thetamaxDegrees, build.warnings);
  const float r = std::abs(radius);
  const float z0 = std::clamp(zmin, -r, r), z1 = std::clamp(zmax, -r, r);
  if (r == 0 || phiMax == 0 || z0 == z1) return build;
  // z = radius sin(theta), so a negative radius reverses the latitudes along with the points.
  const float thetaMin = shading::safeAsin(z0 / radius);
  const float thetaMax = shading::safeAsin(z1 / radius);
  build.primitives =
      makePatchPrimitives(std::make_shared<const Sphere>(radius, thetaMin, thetaMax, phiMax,
                                                         objectToCamera, std::move(colours)),
                          attributes, key);
  return build;
}

SurfaceBuild makeDisk(float height, float radius, float thetamaxDegrees,
                      const Matrix4& objectToCamera, std::shared_ptr<const Attributes> attributes,
                      uint64_t key, const QuadricVariables& variables) {
  if (!std::isfinite(height) || !std::isfinite(radius) || !std::isfinite(thetamaxDegrees))
    return SurfaceBuild::failure("height, radius and thetamax must be finite");
  if (!objectToCamera.isFinite()) return SurfaceBuild::failure(kNonFiniteTransform);

  SurfaceBuild build;
  QuadricColours colours;
  if (PrimitiveMessage error = readColours(variables, *attributes, colours, build.warnings);
      !error.text.empty())
    return SurfaceBuild::failure(std::move(error));
  const float phiMax = sweepAngle(thetamaxDegrees, build.warnings);
  if (radius == 0 || phiMax == 0) return build;
  build.primitives = makePatchPrimitives(
      std::make_shared<const Disk>(height, radius, phiMax, objectToCamera, std::move(colours)),
      attributes, key);
  return build;
}

}  // namespace reyes
