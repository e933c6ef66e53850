// A geometric primitive in the REYES loop: bound, then either split into smaller primitives or
// dice into a grid. Geometry is in camera space; children share their parent's data.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "reyes/attributes.h"
#include "reyes/bound.h"
#include "reyes/camera.h"
#include "reyes/grid.h"
#include "shading/rng.h"

namespace reyes {

class RaySceneBuilder;

struct DiceContext {
  const Camera& camera;
  int gridSize = 256;  // Option "limits" "gridsize": most micropolygons in one grid
  // Longest curve strip in raster pixels. A grid lives until the last bucket it touches is done,
  // so strips about a bucket long keep the diced hair in memory to a band of buckets.
  float maxStripLength = std::numeric_limits<float>::infinity();
};

class Primitive {
 public:
  Primitive(std::shared_ptr<const Attributes> attributes, uint64_t key)
      : attributes_(std::move(attributes)), key_(key) {}
  virtual ~Primitive() = default;

  // Camera-space bound, including curve widths.
  virtual Bound3 bound() const = 0;
  // True when dice() would produce a grid of at most ctx.gridSize micropolygons at the
  // attributes' shading rate. Only asked of primitives entirely in front of the eye plane.
  virtual bool diceable(const DiceContext& ctx) const = 0;
  // Appends two or more smaller primitives covering this one. Their keys derive from this key.
  virtual void split(std::vector<std::unique_ptr<Primitive>>& out) const = 0;
  // A grid whose micropolygons are about shadingRate pixels in area.
  virtual std::unique_ptr<ShadingGrid> dice(const DiceContext& ctx) const = 0;
  // Hands the geometry this primitive stands for to the ray-traced scene (reyes/ray_scene.h).
  virtual void addToRayScene(RaySceneBuilder& builder) const = 0;

  const std::shared_ptr<const Attributes>& attributes() const { return attributes_; }
  uint64_t key() const { return key_; }
  int eyeSplits() const { return eyeSplits_; }
  void setEyeSplits(int n) { eyeSplits_ = n; }

  // The key of the child number `index` of a primitive with key `parent`.
  static uint64_t childKey(uint64_t parent, uint64_t index);

 private:
  std::shared_ptr<const Attributes> attributes_;
  uint64_t key_;
  int eyeSplits_ = 0;
};

// False once halving the parameter range [a, b] in float no longer gives two nonempty ranges:
// a piece that far split is diced as it is, so that splitting always ends.
inline bool canHalve(float a, float b) {
  const float m = 0.5f * (a + b);
  return a < m && m < b;
}

inline uint64_t Primitive::childKey(uint64_t parent, uint64_t index) {
  // A hash, so that keys of different split paths do not collide in practice.
  return shading::mixBits(parent * 0x9e3779b97f4a7c15ULL + index + 1);
}

}  // namespace reyes
