// Parametric surfaces in the REYES loop. Sphere, Disk, polygons and subdivision meshes are each a
// ParametricSurface: a set of patches, each a map from the unit square (u, v) into camera space.
// Every patch, and every piece of one after splitting, is a SurfacePatch primitive, so bounding,
// the dicing estimate, splitting and dicing are written once, here; a surface supplies only
// evaluation and a conservative bound.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reyes/bound.h"
#include "reyes/primitive.h"
#include "reyes/primvar.h"
#include "shading/color.h"
#include "shading/transform.h"
#include "shading/vecmath.h"

namespace reyes {

// What a surface knows at one (u, v), in camera space.
struct SurfacePoint {
  Vec3 P, dPdu, dPdv;
  Vec3 N;  // a shading normal from a primitive variable (any length), or zero for none
  Color Cs, Os;
};

class ParametricSurface {
 public:
  // `objectToCamera` carried the surface into camera space; only its handedness is kept.
  explicit ParametricSurface(const shading::Matrix4& objectToCamera)
      : mirrored_(objectToCamera.swapsHandedness()) {}
  virtual ~ParametricSurface() = default;

  virtual int patchCount() const = 0;
  // (u, v) in [0, 1]^2, or past an edge as continuesPast() says. In object space dPdu x dPdv points
  // to the surface's front side before Attributes::reverseOrientation; in camera space it still
  // does unless mirrored().
  virtual SurfacePoint evaluate(int patch, float u, float v) const = 0;
  // A camera-space bound containing every point the patch evaluates to over `range`.
  virtual Bound3 bound(int patch, const ParamRange& range) const = 0;
  // True when every u and v line is straight (bilinear patches): then pieces diced at different
  // rates meet without gaps, and their grids need not overlap.
  virtual bool isolinesAreStraight() const { return false; }
  // The sides of a patch's unit square.
  enum class Edge { U0, U1, V0, V1 };
  // True when the surface goes on past `edge` of `patch` in a neighbouring patch that is diced
  // on its own, and may be overlapped there: evaluate() then takes a (u, v) up to 1/64 past that
  // edge to the neighbour's points, and bound() covers them. Grids reach over such edges as
  // pieces of one patch reach over their seams, since the two sides' dicing rates differ. Only
  // opaque surfaces say so: the hider counts a layer seen twice as one within a patch only.
  virtual bool continuesPast(int /*patch*/, Edge /*edge*/) const { return false; }
  // True when the object-to-camera transform swaps handedness, so that camera-space
  // dPdu x dPdv points to the back. RISpec flips the orientation along with the handedness:
  // a mirror alone never turns a surface inside out.
  bool mirrored() const { return mirrored_; }

 private:
  bool mirrored_;
};

// Whether the front of `surface` lies opposite its camera-space dPdu x dPdv: a reversed
// orientation (Attributes::reverseOrientation) or a mirroring transform, but not both.
inline bool frontIsReversed(const ParametricSurface& surface, bool reverseOrientation) {
  return reverseOrientation != surface.mirrored();
}

// The outcome of a surface factory: its primitives, or an error when the request is rejected.
// Warnings may accompany primitives, and a valid request may have no primitives (a sphere of
// radius 0). Messages do not name the request; the RIB layer adds it and the position.
struct SurfaceBuild {
  std::vector<std::unique_ptr<Primitive>> primitives;
  PrimitiveMessage error;  // no text when the request is accepted
  std::vector<PrimitiveMessage> warnings;

  bool ok() const { return error.text.empty(); }
  static SurfaceBuild failure(PrimitiveMessage message) {
    SurfaceBuild build;
    build.error = std::move(message);
    return build;
  }
  // An error about the request as a whole.
  static SurfaceBuild failure(std::string text) {
    return failure(PrimitiveMessage{std::move(text), {}});
  }
};

// Micropolygons of a grid along u and v.
struct DiceResolution {
  int nu = 1, nv = 1;
};

// One patch of a surface over a parameter range.
class SurfacePatch final : public Primitive {
 public:
  SurfacePatch(std::shared_ptr<const ParametricSurface> surface, int patch, ParamRange range,
               std::shared_ptr<const Attributes> attributes, uint64_t key);

  Bound3 bound() const override { return bound_; }
  bool diceable(const DiceContext& ctx) const override;
  // Halves the range across its longer side in camera space.
  void split(std::vector<std::unique_ptr<Primitive>>& out) const override;
  std::unique_ptr<ShadingGrid> dice(const DiceContext& ctx) const override;
  void addToRayScene(RaySceneBuilder& builder) const override;

  // The grid resolution at the attributes' shading rate: along each parametric direction,
  // ceil(longest raster length of a sampled iso-line / sqrt(shadingRate)), at least 1. Null
  // when a sample does not project to a finite raster position.
  std::optional<DiceResolution> diceResolution(const Camera& camera) const;
  ParamRange overlappingRange() const;

  const ParamRange& range() const { return range_; }

 private:
  std::shared_ptr<const ParametricSurface> surface_;
  int patch_;
  ParamRange range_;
  Bound3 bound_;
};

// The unit normal on the front side at (u, v) of a patch, given the evaluation `s` there: the
// shading normal s.N turned to the front when there is one, else dPdu x dPdv, reversed where
// frontIsReversed(surface, reverseOrientation). Where that vanishes (a pole) it is taken a
// little way toward the middle of `range`, the piece being diced.
Vec3 frontNormal(const ParametricSurface& surface, int patch, const ParamRange& range,
                 const SurfacePoint& s, float u, float v, bool reverseOrientation);

// One SurfacePatch over the whole unit square per patch of `surface`. A single patch gets `key`;
// several get Primitive::childKey(key, index).
std::vector<std::unique_ptr<Primitive>> makePatchPrimitives(
    const std::shared_ptr<const ParametricSurface>& surface,
    const std::shared_ptr<const Attributes>& attributes, uint64_t key);

}  // namespace reyes
