// Procedural "DelayedReadArchive": a primitive that stands for a RIB archive by its bound alone
// and reads the archive only when a bucket first needs more than that bound, as in RenderMan;
// or before rendering, when the ray-traced scene needs all of the geometry.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "reyes/graphics_state.h"
#include "reyes/primitive.h"
#include "reyes/rib/diagnostics.h"
#include "reyes/rib/ri_types.h"
#include "reyes/rib/source_location.h"

namespace reyes {

class DelayedArchivePrimitive final : public Primitive {
 public:
  // `path` is resolved already; `bound` is in the object space of `context.objectToWorld`.
  // Problems in the archive are reported to `diag` when it is read, with the include chain
  // through `location`, the Procedural request; `diag` must outlive the primitive.
  DelayedArchivePrimitive(std::string path, const rib::Bound& bound, rib::SourceLocation location,
                          ArchiveContext context, rib::Diagnostics& diag);

  Bound3 bound() const override { return bound_; }
  // An archive is never diced: it must be read (split) to be seen.
  bool diceable(const DiceContext&) const override { return false; }
  // Reads the archive, starting from the graphics state of the Procedural, and appends the
  // primitives it makes (perhaps none). Safe to call from render threads.
  void split(std::vector<std::unique_ptr<Primitive>>& out) const override;
  std::unique_ptr<ShadingGrid> dice(const DiceContext&) const override { return nullptr; }
  // Ray tracing needs the geometry before rendering: reads the archive now and keeps what it
  // made for split(), so that the archive is read (and its problems reported) once, and its
  // grids come from the very geometry the ray scene holds (ShadingGrid::source).
  void addToRayScene(RaySceneBuilder& builder) const override;

  const std::string& path() const { return path_; }

 private:
  void read(std::vector<std::unique_ptr<Primitive>>& out) const;

  std::string path_;
  rib::SourceLocation location_;
  ArchiveContext context_;
  rib::Diagnostics& diag_;
  Bound3 bound_;
  mutable std::mutex mutex_;
  // What addToRayScene read, until split() takes it.
  mutable std::optional<std::vector<std::unique_ptr<Primitive>>> readAhead_;
};

}  // namespace reyes
