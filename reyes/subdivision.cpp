#include "reyes/subdivision.h"

#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace reyes {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;
using shading::Matrix4;

// Levels of adaptive refinement around extraordinary vertices and creases before the Gregory
// end caps, which match the limit position and tangents at their corners exactly and stay
// within a tiny distance of the limit surface elsewhere. Each level adds a ring of patches
// around every extraordinary vertex; level 4 roughly doubled the build time of a mesh with
// many of them.
constexpr int kMaxIsolation = 3;
// Control points of the largest patch type used: a Gregory basis patch.
constexpr int kMaxPatchPoints = 20;

// A point as OpenSubdiv's interpolation templates want it.
struct ControlPoint {
  Vec3 p;

  void Clear(void* = nullptr) { p = {}; }
  void AddWithWeight(const ControlPoint& src, float weight) { p += src.p * weight; }
};

// OpenSubdiv reports problems through process-wide callbacks that print by default. While one
// of these is alive, what it reports on this thread becomes a warning of the build instead.
thread_local std::vector<PrimitiveMessage>* osdMessages = nullptr;

class OsdMessageCapture {
 public:
  explicit OsdMessageCapture(std::vector<PrimitiveMessage>& sink) {
    static std::once_flag installed;
    std::call_once(installed, [] {
      Far::SetErrorCallback([](Far::ErrorType, const char* message) { record(message); });
      Far::SetWarningCallback([](const char* message) { record(message); });
    });
    osdMessages = &sink;
  }
  ~OsdMessageCapture() { osdMessages = nullptr; }
  OsdMessageCapture(const OsdMessageCapture&) = delete;
  OsdMessageCapture& operator=(const OsdMessageCapture&) = delete;

 private:
  static void record(const char* message) {
    if (osdMessages) osdMessages->push_back({std::string("OpenSubdiv: ") + message, {}});
  }
};

// The Bezier control points of the cubic through samples at t = 0, 1/3, 2/3, 1: the inverse of
// the Bernstein basis evaluated there. Rows sum to 1.
constexpr std::array<std::array<float, 4>, 4> kSamplesToBezier{{
    {1, 0, 0, 0},
    {-5.f / 6, 3, -1.5f, 1.f / 3},
    {1.f / 3, -1.5f, 3, -5.f / 6},
    {0, 0, 0, 1},
}};

// A Ptex face's edges, counter-clockwise: 0 along v = 0, 1 along u = 1, 2 along v = 1, 3 along
// u = 0. In edge e's frame a point is (u, v) = origin + t along + s inward, where t in [0, 1]
// runs counter-clockwise and s is the distance into the face (inward is `along` turned left).
struct EdgeFrame {
  float originU, originV, alongU, alongV;
};
constexpr EdgeFrame kEdgeFrames[4] = {{0, 0, 1, 0}, {1, 0, 0, 1}, {1, 1, -1, 0}, {0, 1, 0, -1}};

struct ParamUV {
  float u, v;
};

ParamUV edgePoint(int e, float t, float s) {
  const EdgeFrame& f = kEdgeFrames[e];
  return {f.originU + f.alongU * t - f.alongV * s, f.originV + f.alongV * t + f.alongU * s};
}

std::pair<float, float> edgeCoordinates(int e, ParamUV p) {
  const EdgeFrame& f = kEdgeFrames[e];
  const float du = p.u - f.originU, dv = p.v - f.originV;
  return {du * f.alongU + dv * f.alongV, dv * f.alongU - du * f.alongV};
}

int ptexEdge(ParametricSurface::Edge edge) {
  switch (edge) {
    case ParametricSurface::Edge::V0:
      return 0;
    case ParametricSurface::Edge::U1:
      return 1;
    case ParametricSurface::Edge::V1:
      return 2;
    case ParametricSurface::Edge::U0:
      return 3;
  }
  return 0;
}

// The Ptex faces and their edges across the four edges of one Ptex face (-1: none), and, for a
// quadrant of a face that is not a quad, that face's first Ptex face and corner count.
struct PtexAdjacency {
  std::array<int, 4> faces, edges;
  int firstQuadrant = -1, corners = 4;  // -1: a quad
  bool isQuadrant() const { return firstQuadrant >= 0; }
};

// One patch of the table over part of a Ptex face.
struct FacePatch {
  Far::PatchTable::PatchHandle handle;
  ParamRange domain;  // in the face's (u, v)
  bool bicubic;       // a regular B-spline patch; otherwise within its control points' hull
};

// The limit surface of a mesh, one patch per Ptex face that has a surface (holes and, without
// boundary interpolation, the faces at the boundary have none).
class SubdivisionSurface final : public ParametricSurface {
 public:
  // `adjacency` holds, per Ptex face, what lies across each of its edges (ptexAdjacency()); an
  // opaque surface's faces reach over the edges that another face with a surface continues.
  SubdivisionSurface(const Matrix4& objectToCamera, std::unique_ptr<const Far::PatchTable> table,
                     std::vector<Vec3> points, const std::vector<PtexAdjacency>& adjacency,
                     Color cs, Color os)
      : ParametricSurface(objectToCamera),
        table_(std::move(table)),
        map_(*table_),
        points_(std::move(points)),
        cs_(cs),
        os_(os) {
    collectFaces();
    if (std::min({os.r, os.g, os.b}) >= 1) linkNeighbours(adjacency);
  }

  int patchCount() const override { return static_cast<int>(faces_.size()); }

  bool continuesPast(int patch, Edge edge) const override {
    return faces_[patch].across[ptexEdge(edge)][0].patch >= 0;
  }

  SurfacePoint evaluate(int patch, float u, float v) const override {
    // Past an edge that another face continues, the point is the neighbour's (grids reach past
    // such edges only). Past a corner it is the corner: mapped across either edge it left
    // pinholes at vertices of valence 5, where the faces around do not turn by right angles.
    const float pastU = std::max(-u, u - 1), pastV = std::max(-v, v - 1);
    if (pastU > 0 && pastV <= 0 && continuesPast(patch, u < 0 ? Edge::U0 : Edge::U1))
      return evaluateAcross(patch, ptexEdge(u < 0 ? Edge::U0 : Edge::U1), u, v);
    if (pastV > 0 && pastU <= 0 && continuesPast(patch, v < 0 ? Edge::V0 : Edge::V1))
      return evaluateAcross(patch, ptexEdge(v < 0 ? Edge::V0 : Edge::V1), u, v);
    return evaluateOn(patch, std::clamp(u, 0.f, 1.f), std::clamp(v, 0.f, 1.f));
  }

  Bound3 bound(int patch, const ParamRange& range) const override {
    const ParamRange on{std::max(range.u0, 0.f), std::min(range.u1, 1.f), std::max(range.v0, 0.f),
                        std::min(range.v1, 1.f)};
    Bound3 b = boundOn(patch, on);
    // Past an edge lie the neighbours' strips along the shared edge, from edge coordinate t0 to
    // t1 and `past` deep.
    const auto across = [&](Edge edge, float past, float t0, float t1) {
      if (past <= 0 || !continuesPast(patch, edge)) return;
      for (const Span& span : faces_[patch].across[ptexEdge(edge)]) {
        const float from = std::max(t0, span.t0), to = std::min(t1, span.t1);
        if (span.patch < 0 || from > to) continue;
        const ParamUV p = edgePoint(span.edge, span.alongThere(from), 0);
        const ParamUV q = edgePoint(span.edge, span.alongThere(to), span.depthThere(-past));
        b.extend(boundOn(span.patch, {std::min(p.u, q.u), std::max(p.u, q.u), std::min(p.v, q.v),
                                      std::max(p.v, q.v)}));
      }
    };
    across(Edge::V0, -range.v0, on.u0, on.u1);
    across(Edge::U1, range.u1 - 1, on.v0, on.v1);
    across(Edge::V1, range.v1 - 1, 1 - on.u1, 1 - on.u0);
    across(Edge::U0, -range.u0, 1 - on.v1, 1 - on.v0);
    return b;
  }

 private:
  // A part [t0, t1] of an edge and the face across it. The two run along the shared edge in
  // opposite directions, a quad's edge over half an edge of each of two quadrants of a face that
  // is not a quad (Ptex's layout): edge coordinates (t, s) here are (offset + scale t, -|scale| s)
  // at its edge there.
  struct Span {
    float t0 = 0, t1 = 1;
    int patch = -1;  // index into faces_; -1 where nothing that may be overlapped lies past
    int edge = 0;    // its Ptex edge
    float offset = 1, scale = -1;
    float alongThere(float t) const { return offset + scale * t; }
    float depthThere(float s) const { return -std::abs(scale) * s; }
  };
  struct Face {
    int ptexFace;
    std::vector<FacePatch> patches;
    std::array<std::array<Span, 2>, 4> across;  // by Ptex edge; the second span for a quad's
                                                // edge along a face that is not a quad
  };

  // The point at (u, v) past Ptex edge e of `patch` (u or v along the edge already within it),
  // from the face across, with its derivatives turned into this face's (u, v).
  SurfacePoint evaluateAcross(int patch, int e, float u, float v) const {
    const auto [t, s] = edgeCoordinates(e, {u, v});
    const std::array<Span, 2>& spans = faces_[patch].across[e];
    const Span& span = spans[1].patch >= 0 && t > spans[1].t0 ? spans[1] : spans[0];
    const ParamUV there = edgePoint(span.edge, span.alongThere(t), span.depthThere(s));
    SurfacePoint p =
        evaluateOn(span.patch, std::clamp(there.u, 0.f, 1.f), std::clamp(there.v, 0.f, 1.f));
    const EdgeFrame& fn = kEdgeFrames[span.edge];
    const Vec3 dPdt = (p.dPdu * fn.alongU + p.dPdv * fn.alongV) * span.scale;
    const Vec3 dPds = (p.dPdv * fn.alongU - p.dPdu * fn.alongV) * -std::abs(span.scale);
    const EdgeFrame& f = kEdgeFrames[e];
    p.dPdu = dPdt * f.alongU - dPds * f.alongV;
    p.dPdv = dPdt * f.alongV + dPds * f.alongU;
    return p;
  }

  void linkNeighbours(const std::vector<PtexAdjacency>& adjacency) {
    std::vector<int> patchOf(adjacency.size(), -1);
    for (size_t i = 0; i < faces_.size(); ++i)
      patchOf[faces_[i].ptexFace] = static_cast<int>(i);
    for (Face& face : faces_)
      for (int e = 0; e < 4; ++e) {
        const PtexAdjacency& here = adjacency[face.ptexFace];
        const int other = here.faces[e];
        if (other < 0 || patchOf[other] < 0) continue;
        const PtexAdjacency& there = adjacency[other];
        std::array<Span, 2>& spans = face.across[e];
        if (here.isQuadrant() == there.isQuadrant()) {
          spans[0] = {0, 1, patchOf[other], here.edges[e], 1, -1};
        } else if (here.isQuadrant()) {
          // Half of the quad's edge: the half at this quadrant's corner, where its edge 0 starts
          // and its edge 3 ends.
          spans[0] = e == 0 ? Span{0, 1, patchOf[other], here.edges[e], 1, -0.5f}
                            : Span{0, 1, patchOf[other], here.edges[e], 0.5f, -0.5f};
        } else {
          // Ptex names the quadrant whose edge 3 meets the first half of the quad's edge; the
          // quadrant before it meets the second half with its edge 0.
          const int previous = there.firstQuadrant +
                               (other - there.firstQuadrant + there.corners - 1) % there.corners;
          if (patchOf[previous] < 0) continue;
          spans[0] = {0, 0.5f, patchOf[other], 3, 1, -2};
          spans[1] = {0.5f, 1, patchOf[previous], 0, 2, -2};
        }
      }
  }

  SurfacePoint evaluateOn(int patch, float u, float v) const {
    // Every face in faces_ is covered by patches, so the lookup always succeeds.
    const Far::PatchTable::PatchHandle& handle = *map_.FindPatch(faces_[patch].ptexFace, u, v);
    std::array<float, kMaxPatchPoints> wP, wDu, wDv;
    table_->EvaluateBasis(handle, u, v, wP.data(), wDu.data(), wDv.data());
    const Far::ConstIndexArray cvs = table_->GetPatchVertices(handle);
    SurfacePoint s;
    for (int k = 0; k < cvs.size(); ++k) {
      const Vec3& p = points_[cvs[k]];
      s.P += p * wP[k];
      s.dPdu += p * wDu[k];
      s.dPdv += p * wDv[k];
    }
    s.Cs = cs_;
    s.Os = os_;
    return s;
  }

  Bound3 boundOn(int patch, const ParamRange& range) const {
    Bound3 b;
    for (const FacePatch& fp : faces_[patch].patches) {
      const ParamRange part{std::max(range.u0, fp.domain.u0), std::min(range.u1, fp.domain.u1),
                            std::max(range.v0, fp.domain.v0), std::min(range.v1, fp.domain.v1)};
      if (part.u0 > part.u1 || part.v0 > part.v1) continue;
      b.extend(fp.bicubic ? bezierHullBound(fp.handle, part) : controlHullBound(fp.handle));
    }
    return b;
  }

  void collectFaces() {
    std::vector<std::vector<FacePatch>> byPtexFace;
    for (int array = 0; array < table_->GetNumPatchArrays(); ++array) {
      const bool bicubic =
          table_->GetPatchArrayDescriptor(array).GetType() == Far::PatchDescriptor::REGULAR;
      for (int i = 0; i < table_->GetNumPatches(array); ++i) {
        const Far::PatchParam param = table_->GetPatchParam(array, i);
        ParamRange domain;
        param.Unnormalize(domain.u0, domain.v0);
        param.Unnormalize(domain.u1, domain.v1);
        // The map's handle for the patch is the one found at the middle of its domain.
        const int face = param.GetFaceId();
        const Far::PatchTable::PatchHandle* handle =
            map_.FindPatch(face, 0.5 * (domain.u0 + domain.u1), 0.5 * (domain.v0 + domain.v1));
        if (face >= static_cast<int>(byPtexFace.size())) byPtexFace.resize(face + 1);
        byPtexFace[face].push_back({*handle, domain, bicubic});
      }
    }
    for (size_t face = 0; face < byPtexFace.size(); ++face)
      if (!byPtexFace[face].empty())
        faces_.push_back({static_cast<int>(face), std::move(byPtexFace[face]), {}});
  }

  // The part of a bicubic patch over `part` is a bicubic too: its Bezier control points,
  // found from 4 x 4 samples, bound it.
  Bound3 bezierHullBound(const Far::PatchTable::PatchHandle& handle, const ParamRange& part) const {
    const Far::ConstIndexArray cvs = table_->GetPatchVertices(handle);
    std::array<std::array<Vec3, 4>, 4> samples;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const float u = part.u0 + (part.u1 - part.u0) * (i / 3.f);
        const float v = part.v0 + (part.v1 - part.v0) * (j / 3.f);
        std::array<float, kMaxPatchPoints> w;
        table_->EvaluateBasis(handle, u, v, w.data());
        Vec3 p;
        for (int k = 0; k < cvs.size(); ++k)
          p += points_[cvs[k]] * w[k];
        samples[j][i] = p;
      }
    Bound3 b;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        Vec3 bezier;
        for (int l = 0; l < 4; ++l)
          for (int k = 0; k < 4; ++k)
            bezier += samples[l][k] * (kSamplesToBezier[j][l] * kSamplesToBezier[i][k]);
        b.extend(bezier);
      }
    // The samples and the solve round; the hull must still contain every evaluated point.
    const Vec3 size = b.hi - b.lo;
    b.grow(1e-5f * std::max({size.x, size.y, size.z, length(b.lo), length(b.hi)}));
    return b;
  }

  // Gregory patches blend their control points with non-negative weights.
  Bound3 controlHullBound(const Far::PatchTable::PatchHandle& handle) const {
    Bound3 b;
    for (Far::Index cv : table_->GetPatchVertices(handle))
      b.extend(points_[cv]);
    return b;
  }

  std::unique_ptr<const Far::PatchTable> table_;
  Far::PatchMap map_;
  std::vector<Vec3> points_;  // refined vertices, then the end caps' local points; camera space
  std::vector<Face> faces_;
  Color cs_, os_;
};

// Which Ptex face and edge lies across each edge of every Ptex face of the base mesh.
std::vector<PtexAdjacency> ptexAdjacency(const Far::TopologyRefiner& refiner) {
  const Far::PtexIndices ptex(refiner);
  std::vector<PtexAdjacency> adjacency(ptex.GetNumFaces());
  const Far::TopologyLevel& base = refiner.GetLevel(0);
  for (int face = 0; face < base.GetNumFaces(); ++face) {
    const int corners = base.GetFaceVertices(face).size();
    const int first = ptex.GetFaceId(face);
    for (int quadrant = 0; quadrant < (corners == 4 ? 1 : corners); ++quadrant) {
      PtexAdjacency& a = adjacency[first + quadrant];
      ptex.GetAdjacency(refiner, face, quadrant, a.faces.data(), a.edges.data());
      if (corners != 4) a.firstQuadrant = first, a.corners = corners;
    }
  }
  return adjacency;
}

// The mesh's tags, checked, in the form OpenSubdiv takes them.
struct MeshTags {
  Sdc::Options::VtxBoundaryInterpolation boundary = Sdc::Options::VTX_BOUNDARY_NONE;
  std::vector<Far::Index> creasePairs;  // two vertices per edge
  std::vector<float> creaseSharpness;   // one per edge
  std::vector<Far::Index> corners;
  std::vector<float> cornerSharpness;
  std::vector<Far::Index> holes;
};

// One tag's arguments.
struct Tag {
  std::string_view name;
  std::span<const int> ints;
  std::span<const float> floats;
};

bool inRange(std::span<const int> indices, int count) {
  return std::all_of(indices.begin(), indices.end(),
                     [count](int i) { return i >= 0 && i < count; });
}

bool validSharpness(std::span<const float> values) {
  return std::all_of(values.begin(), values.end(),
                     [](float s) { return std::isfinite(s) && s >= 0; });
}

// Adds one tag to `out`. Returns why it is ignored, or an empty string.
std::string addTag(const Tag& tag, int pointCount, int faceCount, MeshTags& out) {
  const size_t ni = tag.ints.size(), nf = tag.floats.size();
  if (tag.name == "interpolateboundary") {
    if (ni > 1 || nf > 0) return "takes at most one integer";
    const int mode = ni == 0 ? 1 : tag.ints[0];
    if (mode < 0 || mode > 2) return "mode " + std::to_string(mode) + " is not 0, 1 or 2";
    constexpr std::array kModes{Sdc::Options::VTX_BOUNDARY_NONE,
                                Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER,
                                Sdc::Options::VTX_BOUNDARY_EDGE_ONLY};
    out.boundary = kModes[mode];
    return {};
  }
  if (tag.name == "crease") {
    if (ni < 2 || (nf != 1 && nf != ni - 1))
      return "needs two or more vertices and one sharpness, or one per edge";
    if (!inRange(tag.ints, pointCount)) return "has a vertex index out of range";
    if (!validSharpness(tag.floats)) return "has a sharpness that is negative or not finite";
    for (size_t e = 0; e + 1 < ni; ++e) {
      out.creasePairs.push_back(tag.ints[e]);
      out.creasePairs.push_back(tag.ints[e + 1]);
      out.creaseSharpness.push_back(tag.floats[nf == 1 ? 0 : e]);
    }
    return {};
  }
  if (tag.name == "corner") {
    if (ni < 1 || (nf != 1 && nf != ni))
      return "needs vertices and one sharpness, or one per vertex";
    if (!inRange(tag.ints, pointCount)) return "has a vertex index out of range";
    if (!validSharpness(tag.floats)) return "has a sharpness that is negative or not finite";
    for (size_t v = 0; v < ni; ++v) {
      out.corners.push_back(tag.ints[v]);
      out.cornerSharpness.push_back(tag.floats[nf == 1 ? 0 : v]);
    }
    return {};
  }
  if (tag.name == "hole") {
    if (nf > 0) return "takes face indices only";
    if (!inRange(tag.ints, faceCount)) return "has a face index out of range";
    out.holes.insert(out.holes.end(), tag.ints.begin(), tag.ints.end());
    return {};
  }
  return "is not supported";
}

// Splits the tag arrays into tags and adds each; a tag with bad arguments is ignored with a
// warning. Returns an error when the arrays do not fit together.
std::string readTags(const rib::SubdivisionTags& tags, int pointCount, int faceCount, MeshTags& out,
                     std::vector<PrimitiveMessage>& warnings) {
  if (tags.argCounts.size() != 2 * tags.names.size())
    return "tags need two argument counts each: " + std::to_string(tags.names.size()) + " tags, " +
           std::to_string(tags.argCounts.size()) + " counts";
  size_t nextInt = 0, nextFloat = 0;
  for (size_t t = 0; t < tags.names.size(); ++t) {
    const int ni = tags.argCounts[2 * t], nf = tags.argCounts[2 * t + 1];
    if (ni < 0 || nf < 0 || nextInt + ni > tags.ints.size() || nextFloat + nf > tags.floats.size())
      return "tag \"" + tags.names[t] + "\" has more arguments than the tag arrays hold";
    const Tag tag{tags.names[t], std::span(tags.ints).subspan(nextInt, ni),
                  std::span(tags.floats).subspan(nextFloat, nf)};
    nextInt += ni;
    nextFloat += nf;
    if (std::string why = addTag(tag, pointCount, faceCount, out); !why.empty())
      warnings.push_back({"tag \"" + tags.names[t] + "\" " + why + ": ignored", {}});
  }
  if (nextInt != tags.ints.size() || nextFloat != tags.floats.size())
    return "the tag arrays hold more arguments than the tags use";
  return {};
}

// Checks the faces against each other and the `available` points of P. Returns an error
// message, or an empty string and the number of points the faces use.
std::string checkTopology(std::span<const int> nvertices, std::span<const int> vertices,
                          size_t available, int& pointCount) {
  size_t corners = 0;
  for (size_t f = 0; f < nvertices.size(); ++f) {
    if (nvertices[f] < 3)
      return "face " + std::to_string(f) + " has " + std::to_string(nvertices[f]) +
             " vertices; a face needs at least 3";
    corners += static_cast<size_t>(nvertices[f]);
  }
  if (corners != vertices.size())
    return "nvertices add up to " + std::to_string(corners) + " but there are " +
           std::to_string(vertices.size()) + " vertex indices";
  int maxIndex = -1;
  size_t first = 0;
  for (size_t f = 0; f < nvertices.size(); ++f) {
    const std::span<const int> face = vertices.subspan(first, nvertices[f]);
    first += face.size();
    for (size_t k = 0; k < face.size(); ++k) {
      if (face[k] < 0) return "vertex index " + std::to_string(face[k]) + " is negative";
      maxIndex = std::max(maxIndex, face[k]);
      // OpenSubdiv cannot build a face that visits a vertex twice.
      if (std::find(face.begin(), face.begin() + k, face[k]) != face.begin() + k)
        return "face " + std::to_string(f) + " uses vertex " + std::to_string(face[k]) + " twice";
    }
  }
  const size_t used = maxIndex < 0 ? 0 : static_cast<size_t>(maxIndex) + 1;
  if (used > available)
    return "the faces use " + std::to_string(used) + " points but \"P\" has " +
           std::to_string(available);
  pointCount = static_cast<int>(used);
  return {};
}

// Unpacks P into camera space. Returns an error message about P, or an empty string.
std::string readPoints(std::span<const float> P, int pointCount, const Matrix4& objectToCamera,
                       std::vector<ControlPoint>& out, std::vector<PrimitiveMessage>& warnings) {
  if (P.size() % 3 != 0)
    return "\"P\" has " + std::to_string(P.size()) + " values, not a whole number of points";
  if (P.size() / 3 > static_cast<size_t>(pointCount))
    warnings.push_back({"\"P\" has " + std::to_string(P.size() / 3) + " points; the faces use " +
                            std::to_string(pointCount),
                        "P"});
  // Subdivision commutes with affine maps, so the mesh is refined in camera space.
  out.resize(pointCount);
  for (int i = 0; i < pointCount; ++i) {
    const Vec3 p{P[3 * i], P[3 * i + 1], P[3 * i + 2]};
    if (!shading::isFinite(p)) return "\"P\" has a value that is not finite";
    out[i].p = objectToCamera.transformPoint(p);
  }
  return {};
}

// Refines `points` (the base vertices, then room for every refined vertex and local point)
// through every level of `refiner` and computes the end caps' local points.
void refinePoints(const Far::TopologyRefiner& refiner, const Far::PatchTable& table,
                  std::vector<ControlPoint>& points) {
  const Far::PrimvarRefiner primvarRefiner(refiner);
  ControlPoint* src = points.data();
  for (int level = 1; level <= refiner.GetMaxLevel(); ++level) {
    ControlPoint* dst = src + refiner.GetLevel(level - 1).GetNumVertices();
    primvarRefiner.Interpolate(level, src, dst);
    src = dst;
  }
  if (table.GetNumLocalPoints() > 0)
    table.ComputeLocalPointValues(points.data(), points.data() + refiner.GetNumVerticesTotal());
}

}  // namespace

SurfaceBuild makeSubdivisionMesh(std::string_view scheme, std::span<const int> nvertices,
                                 std::span<const int> vertices, const rib::SubdivisionTags& tags,
                                 std::span<const float> P, const Matrix4& objectToCamera,
                                 std::shared_ptr<const Attributes> attributes, uint64_t key) {
  if (scheme != "catmull-clark")
    return SurfaceBuild::failure("scheme \"" + std::string(scheme) +
                                 "\" is not supported (only \"catmull-clark\")");
  if (!objectToCamera.isFinite())
    return SurfaceBuild::failure("the current transform is not finite");
  int pointCount = 0;
  if (std::string error = checkTopology(nvertices, vertices, P.size() / 3, pointCount);
      !error.empty())
    return SurfaceBuild::failure(std::move(error));

  SurfaceBuild build;
  MeshTags meshTags;
  const int faceCount = static_cast<int>(nvertices.size());
  if (std::string error = readTags(tags, pointCount, faceCount, meshTags, build.warnings);
      !error.empty())
    return SurfaceBuild::failure(std::move(error));
  std::vector<ControlPoint> points;
  if (std::string error = readPoints(P, pointCount, objectToCamera, points, build.warnings);
      !error.empty())
    return SurfaceBuild::failure(PrimitiveMessage{std::move(error), "P"});
  if (faceCount == 0) return build;

  Far::TopologyDescriptor mesh;
  mesh.numVertices = pointCount;
  mesh.numFaces = faceCount;
  mesh.numVertsPerFace = nvertices.data();
  mesh.vertIndicesPerFace = vertices.data();
  mesh.numCreases = static_cast<int>(meshTags.creaseSharpness.size());
  mesh.creaseVertexIndexPairs = meshTags.creasePairs.data();
  mesh.creaseWeights = meshTags.creaseSharpness.data();
  mesh.numCorners = static_cast<int>(meshTags.corners.size());
  mesh.cornerVertexIndices = meshTags.corners.data();
  mesh.cornerWeights = meshTags.cornerSharpness.data();
  mesh.numHoles = static_cast<int>(meshTags.holes.size());
  mesh.holeIndices = meshTags.holes.data();

  const OsdMessageCapture capture(build.warnings);
  Sdc::Options sdcOptions;
  sdcOptions.SetVtxBoundaryInterpolation(meshTags.boundary);
  using RefinerFactory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  const std::unique_ptr<Far::TopologyRefiner> refiner(
      RefinerFactory::Create(mesh, RefinerFactory::Options(Sdc::SCHEME_CATMARK, sdcOptions)));
  if (!refiner) {
    std::string error = "OpenSubdiv could not build the mesh";
    if (!build.warnings.empty()) error += " (" + build.warnings.back().text + ")";
    return SurfaceBuild::failure(std::move(error));
  }

  Far::PatchTableFactory::Options patchOptions(kMaxIsolation);
  patchOptions.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  refiner->RefineAdaptive(patchOptions.GetRefineAdaptiveOptions());
  std::unique_ptr<const Far::PatchTable> table(
      Far::PatchTableFactory::Create(*refiner, patchOptions));

  // The pitfall of adaptive refinement with end caps: the patches index the refined vertices
  // of every level followed by the local points, so the buffer must hold both.
  points.resize(refiner->GetNumVerticesTotal() + table->GetNumLocalPoints());
  refinePoints(*refiner, *table, points);
  std::vector<Vec3> positions(points.size());
  std::transform(points.begin(), points.end(), positions.begin(),
                 [](const ControlPoint& c) { return c.p; });

  build.primitives =
      makePatchPrimitives(std::make_shared<const SubdivisionSurface>(
                              objectToCamera, std::move(table), std::move(positions),
                              ptexAdjacency(*refiner), attributes->color, attributes->opacity),
                          attributes, key);
  return build;
}

}  // namespace reyes
