#include "reyes/ray_scene.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "reyes/curves.h"

namespace reyes {
namespace {

using shading::kAnyElement;
using shading::kNoObject;
using shading::Ray;
using shading::RayHit;
using shading::Vec2;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// Below this in every channel a ray's transmittance counts as 0, and traversal stops.
constexpr float kOpaqueTransmittance = 1e-4f;
// Rays per Embree call: a grid's worth, few enough that the scratch of a batch stays in cache.
constexpr size_t kBatch = 256;
// RayScene::selfDistance() in chord errors: 1 / sin(15 degrees), rounded up.
constexpr float kSurfaceSelfDistanceFactor = 4;
// Patch sides of curved surfaces start at this many segments before the chord error is measured.
constexpr int kInitialTessellation = 4;

// Embree's kernels expect flush-to-zero and denormals-are-zero, and run far slower on
// denormals. Set around each call into Embree, and the caller's mode restored after, so that the
// rest of shading computes as it did.
class DenormalsFlushed {
 public:
#if defined(__x86_64__) || defined(__i386__)
  DenormalsFlushed() : saved_(_mm_getcsr()) {
    _mm_setcsr(saved_ | kFlushToZero | kDenormalsZero);
  }
  ~DenormalsFlushed() {
    _mm_setcsr(saved_);
  }

 private:
  static constexpr unsigned kFlushToZero = 0x8000, kDenormalsZero = 0x0040;
  unsigned saved_;
#endif
};

// A piece [t0, t1] of a segment of a curve; Embree's primID indexes them.
struct SegmentRef {
  uint32_t curve = 0, segment = 0;
  float t0 = 0, t1 = 1;

  float t(float u) const { return t0 + (t1 - t0) * std::clamp(u, 0.f, 1.f); }
};

// A patch over a range: what a surface object's triangles were tessellated from.
struct PatchPiece {
  int patch = 0;
  ParamRange range;
};

// One object of the scene and the buffers Embree shares with it.
struct Object {
  uint32_t id = 0;
  std::shared_ptr<const Attributes> attributes;

  // Curves.
  std::shared_ptr<const CurvesData> curves;
  std::vector<SegmentRef> segments;    // by primID
  std::vector<float> controlPoints;    // x y z radius per control point, padded
  std::vector<uint32_t> segmentStart;  // first control point of each segment
  std::vector<float> normals;          // x y z per control point (oriented ribbons), padded
  Color uniformTransmission;           // 1 - the attributes' Os, for curves without an Os primvar

  // Surfaces.
  std::shared_ptr<const ParametricSurface> surface;
  std::vector<PatchPiece> pieces;
  std::vector<float> positions;         // x y z per vertex, padded
  std::vector<Vec2> uv;                 // per vertex, in its piece's patch
  std::vector<uint32_t> vertexIndices;  // 3 per triangle, counter-clockwise about the front
  std::vector<uint32_t> trianglePiece;
  float chordError = 0;

  uint32_t element(uint32_t primID) const {
    return curves ? curves->curve(segments[primID].curve).requestIndex : kAnyElement;
  }
  // 1 - Os at Embree's parameter u of a curve piece. Without an Os primitive variable it is the
  // same everywhere, and known without reading the piece: most hair is opaque, and a shadow ray
  // that stops at its first hit then touches no memory of the curve it hit.
  Color transmission(uint32_t primID, float u) const {
    if (!curves->hasOpacity()) return uniformTransmission;
    const SegmentRef s = segments[primID];
    return transmissionOf(curves->opacity(s.curve, {s.segment, s.t(u)}, attributes->opacity));
  }
  static Color transmissionOf(Color os) {
    return {1 - std::clamp(os.r, 0.f, 1.f), 1 - std::clamp(os.g, 0.f, 1.f),
            1 - std::clamp(os.b, 0.f, 1.f)};
  }
  Vec3 vertex(uint32_t index) const {
    const float* p = positions.data() + 3 * static_cast<size_t>(index);
    return {p[0], p[1], p[2]};
  }
};

// Embree reads shared buffers with 16-byte loads, past the last element too.
void pad(std::vector<float>& buffer) {
  buffer.insert(buffer.end(), 4, 0.f);
}

// Embree draws a flat curve segment as kRibbonTessellation ray-facing quads along it. The
// polyline through their ends strays from the curve by up to d = |B''| / (8 n^2) for n quads,
// and a ray leaving the curve at an angle a to it is out of that ribbon only after
// (width / 2 + d) / sin a, which shading::fibreSelfDistance (width / sin a) must cover: segments
// straying more than kRibbonSag of their width are cut into pieces. (Of the segments of a hairgen
// scalp 2% are; a tenth of the width cut 44% and slowed shadow rays as much as it cost; 8 quads a
// segment, Embree's cost per segment grows more than the pieces saved.)
constexpr int kRibbonTessellation = 4;
constexpr float kRibbonSag = 0.25f;
constexpr int kMaxPiecesPerSegment = 64;

int ribbonPieces(const bezier::Cubic<Vec3>& p, const bezier::Cubic<float>& w) {
  // |B''| <= 6 max |P0 - 2 P1 + P2|, |P1 - 2 P2 + P3|.
  const float curvature =
      6 * std::max(length(p[0] - 2 * p[1] + p[2]), length(p[1] - 2 * p[2] + p[3]));
  const float widest = std::max({w[0], w[1], w[2], w[3]});
  // Tapered to nothing, a tip may not ask for unbounded pieces: a tenth of the widest will do.
  const float narrowest = std::max(std::min({w[0], w[1], w[2], w[3]}), 0.1f * widest);
  const float quads = std::sqrt(curvature / (8 * kRibbonSag * narrowest));
  if (!(quads > kRibbonTessellation)) return 1;
  return static_cast<int>(
      std::min(std::ceil(quads / kRibbonTessellation), static_cast<float>(kMaxPiecesPerSegment)));
}

template <typename T>
bezier::Cubic<T> piece(const bezier::Cubic<T>& b, float t0, float t1) {
  return t0 == 0 && t1 == 1 ? b : bezier::subSegment(b, t0, t1);
}

void convertCurves(Object& object) {
  const CurvesData& data = *object.curves;
  const bool oriented = data.hasNormals();
  std::vector<float>& cp = object.controlPoints;
  std::vector<float>& normals = object.normals;
  // Whether the last control point written ends the previous piece of the same curve.
  bool joined = false;
  const auto add = [&](const SegmentRef& ref, const bezier::Cubic<Vec3>& p,
                       const bezier::Cubic<float>& w, const bezier::Cubic<Vec3>& n) {
    // Embree wants the interpolated radius non-negative; the dicer clamps the width likewise.
    const auto radius = [&](int k) { return std::max(w[k], 0.f) / 2; };
    const size_t count = cp.size() / 4;
    const bool shared = joined && cp[cp.size() - 4] == p[0].x && cp[cp.size() - 3] == p[0].y &&
                        cp[cp.size() - 2] == p[0].z && cp[cp.size() - 1] == radius(0) &&
                        (!oriented || (normals[normals.size() - 3] == n[0].x &&
                                       normals[normals.size() - 2] == n[0].y &&
                                       normals[normals.size() - 1] == n[0].z));
    for (int k = shared ? 1 : 0; k < 4; ++k) {
      cp.insert(cp.end(), {p[k].x, p[k].y, p[k].z, radius(k)});
      if (oriented) normals.insert(normals.end(), {n[k].x, n[k].y, n[k].z});
    }
    object.segmentStart.push_back(static_cast<uint32_t>(shared ? count - 1 : count));
    object.segments.push_back(ref);
    joined = true;
  };
  for (uint32_t c = 0; c < data.curveCount(); ++c) {
    joined = false;
    for (uint32_t s = 0; s < data.curve(c).segments; ++s) {
      const bezier::Cubic<Vec3> p = data.segment(c, s);
      // A segment that is a point has nothing to hit, and Embree gains nothing from it.
      if (p[1] == p[0] && p[2] == p[0] && p[3] == p[0]) {
        joined = false;
        continue;
      }
      const bezier::Cubic<float> w = data.segmentWidth(c, s);
      const bezier::Cubic<Vec3> n = data.segmentNormal(c, s);
      const int pieces = ribbonPieces(p, w);
      for (int k = 0; k < pieces; ++k) {
        const float t0 = static_cast<float>(k) / pieces;
        const float t1 = k + 1 == pieces ? 1.f : static_cast<float>(k + 1) / pieces;
        add({c, s, t0, t1}, piece(p, t0, t1), piece(w, t0, t1), piece(n, t0, t1));
      }
    }
  }
  pad(cp);
  if (oriented) pad(normals);
}

// Tessellates one patch piece into the object's triangles; returns the chord error measured.
float tessellate(Object& object, uint32_t pieceIndex, float tolerance) {
  const ParametricSurface& surface = *object.surface;
  const PatchPiece& piece = object.pieces[pieceIndex];
  const ParamRange& r = piece.range;
  const bool straight = surface.isolinesAreStraight();
  int nu = straight ? 1 : kInitialTessellation, nv = nu;
  // Samples at half steps: even indices are vertices, odd ones the middles of edges and cells.
  std::vector<Vec3> samples;
  float error = 0;
  for (;;) {
    const int su = 2 * nu + 1, sv = 2 * nv + 1;
    samples.resize(static_cast<size_t>(su) * sv);
    for (int j = 0; j < sv; ++j)
      for (int i = 0; i < su; ++i)
        samples[j * su + i] = surface
                                  .evaluate(piece.patch, shading::lerp(i / (su - 1.f), r.u0, r.u1),
                                            shading::lerp(j / (sv - 1.f), r.v0, r.v1))
                                  .P;
    if (straight) break;
    const auto at = [&](int i, int j) { return samples[j * su + i]; };
    const auto sag = [](Vec3 middle, Vec3 a, Vec3 b) { return length(middle - 0.5f * (a + b)); };
    float errorU = 0, errorV = 0, errorDiagonal = 0;
    for (int j = 0; j < sv; j += 2)
      for (int i = 1; i < su; i += 2)
        errorU = std::max(errorU, sag(at(i, j), at(i - 1, j), at(i + 1, j)));
    for (int j = 1; j < sv; j += 2)
      for (int i = 0; i < su; i += 2)
        errorV = std::max(errorV, sag(at(i, j), at(i, j - 1), at(i, j + 1)));
    for (int j = 1; j < sv; j += 2)
      for (int i = 1; i < su; i += 2)
        errorDiagonal = std::max(errorDiagonal, sag(at(i, j), at(i - 1, j - 1), at(i + 1, j + 1)));
    error = std::max({errorU, errorV, errorDiagonal});
    // (A NaN error ends the refinement too.)
    const bool refineU = std::max(errorU, errorDiagonal) > tolerance && nu < kMaxPatchTessellation;
    const bool refineV = std::max(errorV, errorDiagonal) > tolerance && nv < kMaxPatchTessellation;
    if (!refineU && !refineV) break;
    // The sag of a chord grows with the square of its length: aim straight at the tolerance,
    // with a little to spare so that one more round is rarely needed.
    const auto refined = [&](int n, float e) {
      const float wanted = std::ceil(n * 1.05f * std::sqrt(e / tolerance));
      return std::min(kMaxPatchTessellation,
                      std::max(n + 1, static_cast<int>(std::min(wanted, 1e6f))));
    };
    if (refineU) nu = refined(nu, std::max(errorU, errorDiagonal));
    if (refineV) nv = refined(nv, std::max(errorV, errorDiagonal));
  }

  const uint32_t first = static_cast<uint32_t>(object.positions.size() / 3);
  const int su = 2 * nu + 1;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const Vec3 p = samples[2 * j * su + 2 * i];
      object.positions.insert(object.positions.end(), {p.x, p.y, p.z});
      object.uv.push_back({shading::lerp(i / static_cast<float>(nu), r.u0, r.u1),
                           shading::lerp(j / static_cast<float>(nv), r.v0, r.v1)});
    }
  const bool reverse = frontIsReversed(*object.surface, object.attributes->reverseOrientation);
  const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    const Vec3 pa = object.vertex(a), pb = object.vertex(b), pc = object.vertex(c);
    const Vec3 n = cross(pb - pa, pc - pa);
    // Collapsed edges (poles, a triangle as a quad) leave triangles of no area.
    if (!shading::isFinite(pa) || !shading::isFinite(pb) || !shading::isFinite(pc) ||
        !(dot(n, n) > 0))
      return;
    if (reverse) std::swap(b, c);
    object.vertexIndices.insert(object.vertexIndices.end(), {a, b, c});
    object.trianglePiece.push_back(pieceIndex);
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      // Corners (u0, v0), (u1, v0), (u1, v1), (u0, v1): counter-clockwise about dPdu x dPdv.
      const uint32_t a = first + j * (nu + 1) + i, b = a + 1, c = b + nu + 1, d = a + nu + 1;
      add(a, b, c);
      add(a, c, d);
    }
  return error;
}

void convertSurface(Object& object) {
  Bound3 bound;
  for (const PatchPiece& piece : object.pieces)
    bound.extend(object.surface->bound(piece.patch, piece.range));
  float tolerance = kRelativeChordError * length(bound.hi - bound.lo);
  if (!std::isfinite(tolerance)) tolerance = kInfinity;
  for (uint32_t i = 0; i < object.pieces.size(); ++i)
    object.chordError = std::max(object.chordError, tessellate(object, i, tolerance));
  pad(object.positions);
}

// The semi-transparent segments a shadow ray has crossed, so that each counts once (Embree may
// report a segment from every BVH leaf that references it) and so that their product is taken
// in a fixed order, whatever order traversal found them in.
class Crossings {
 public:
  void clear() {
    count_ = 0;
    more_.clear();
  }
  // False when the primitive was crossed already.
  bool add(uint64_t key, Color transmission) {
    const auto end = first_.begin() + std::min(count_, kFirst);
    const auto same = [&](const Crossing& c) { return c.key == key; };
    if (std::any_of(first_.begin(), end, same) || std::any_of(more_.begin(), more_.end(), same))
      return false;
    if (count_ < kFirst) {
      first_[count_] = {key, transmission};
    } else {
      more_.push_back({key, transmission});
    }
    ++count_;
    return true;
  }
  Color product() {
    const auto byKey = [](const Crossing& a, const Crossing& b) { return a.key < b.key; };
    std::span<Crossing> all(first_.data(), std::min(count_, kFirst));
    if (!more_.empty()) {
      more_.insert(more_.end(), all.begin(), all.end());
      all = more_;
    }
    std::sort(all.begin(), all.end(), byKey);
    Color p(1);
    for (const Crossing& c : all)
      p = p * c.transmission;
    return p;
  }

 private:
  struct Crossing {
    uint64_t key;
    Color transmission;
  };
  static constexpr size_t kFirst = 8;
  size_t count_ = 0;
  std::array<Crossing, kFirst> first_;
  std::vector<Crossing> more_;
};

struct RayState {
  Color transmittance{1};  // in the order found: decides when to stop
  Crossings crossings;
};

// What filter functions see: Embree passes them the address of its context, the first member.
struct QueryContext {
  RTCIntersectContext embree;
  const Ray* rays;   // the batch, indexed by RTCRay::id
  RayState* states;  // shadow rays only
  float start;       // Embree's t of each ray's own origin (see RayScene::Impl::rayStart)
};
static_assert(std::is_standard_layout_v<QueryContext>);

QueryContext& queryContext(const RTCFilterFunctionNArguments* args) {
  return *reinterpret_cast<QueryContext*>(args->context);
}

// Hits that are not hits: on the light the ray is aimed at, or on the strand it leaves from.
bool ignored(const Ray& ray, const Object& object, uint32_t primID, float t) {
  if (object.id == ray.target) return true;
  if (object.id != ray.self.object || !(t < ray.selfDistance)) return false;
  return ray.self.element == kAnyElement || object.element(primID) == ray.self.element;
}

void selfAndTargetFilter(const RTCFilterFunctionNArguments* args) {
  const QueryContext& ctx = queryContext(args);
  const auto& object = *static_cast<const Object*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Ray& ray = ctx.rays[RTCRayN_id(args->ray, args->N, i)];
    if (ignored(ray, object, RTCHitN_primID(args->hit, args->N, i),
                RTCRayN_tfar(args->ray, args->N, i) - ctx.start))
      args->valid[i] = 0;
  }
}

// Shadow rays through hair: a semi-transparent strand is crossed, not hit.
void curveOcclusionFilter(const RTCFilterFunctionNArguments* args) {
  const QueryContext& ctx = queryContext(args);
  const auto& object = *static_cast<const Object*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned id = RTCRayN_id(args->ray, args->N, i);
    const uint32_t primID = RTCHitN_primID(args->hit, args->N, i);
    if (ignored(ctx.rays[id], object, primID, RTCRayN_tfar(args->ray, args->N, i) - ctx.start)) {
      args->valid[i] = 0;
      continue;
    }
    const Color transmission = object.transmission(primID, RTCHitN_u(args->hit, args->N, i));
    if (transmission.isBlack()) continue;  // opaque: the hit stands
    RayState& state = ctx.states[id];
    const uint64_t key = static_cast<uint64_t>(object.id) << 32 | primID;
    if (state.crossings.add(key, transmission))
      state.transmittance = state.transmittance * transmission;
    if (state.transmittance.maxComponent() >= kOpaqueTransmittance) args->valid[i] = 0;
  }
}

// Embree takes coordinates up to about 1.8e18 (its FLT_LARGE), and asserts on others.
bool representable(Vec3 v) {
  constexpr float kLargest = 1e18f;
  return std::abs(v.x) <= kLargest && std::abs(v.y) <= kLargest && std::abs(v.z) <= kLargest;
}

bool traceable(const Ray& ray) {
  return representable(ray.origin) && representable(ray.direction) &&
         dot(ray.direction, ray.direction) > 0 && !std::isnan(ray.tMax);
}

// The Embree ray starts `start` before the ray's origin, with tnear = start: hits before the
// origin are outside the ray, and a hit on a curve just past the origin is at least `start`
// from Embree's origin (see RayScene::Impl::rayStart).
void initRay(RTCRay& r, const Ray& ray, unsigned id, float start) {
  const Vec3 o = ray.origin - ray.direction * start;
  r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = start;
  r.tfar = ray.tMax + start;
  r.time = 0;
  r.mask = ~0u;  // Embree is built with ray masks: a zero mask misses everything
  r.id = id;
  r.flags = 0;
}

// Per-thread scratch, reused from call to call.
struct Scratch {
  std::vector<RTCRay> rays;
  std::vector<RTCRayHit> rayHits;
  std::vector<RayState> states;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

Bound3 sceneBound(RTCScene scene) {
  RTCBounds b;
  rtcGetSceneBounds(scene, &b);
  Bound3 out;
  if (b.lower_x <= b.upper_x) {
    out.extend(Vec3{b.lower_x, b.lower_y, b.lower_z});
    out.extend(Vec3{b.upper_x, b.upper_y, b.upper_z});
  }
  return out;
}

// RayScene::Impl::rayStart for these objects: twice the largest curve radius, with a margin for
// rounding, but never more than the scene's size (beyond it no hit is near an origin anyway).
float rayStart(const std::vector<Object>& objects, const Bound3& sceneBound) {
  float largestRadius = 0;
  for (const Object& object : objects)
    for (size_t i = 3; i < object.controlPoints.size(); i += 4)
      largestRadius = std::max(largestRadius, object.controlPoints[i]);
  const float size = sceneBound.empty() ? 0.0f : length(sceneBound.hi - sceneBound.lo);
  const float start = std::min(2.0f * largestRadius * 1.01f, size);
  return std::isfinite(start) ? start : 0.0f;
}

}  // namespace

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Object> objects;
  std::unordered_map<const void*, uint32_t> sourceObjects;
  mutable std::atomic<uint64_t> occlusionRays{0}, intersectionRays{0};
  // Embree drops curve hits closer to the ray's origin than twice the curve's radius (its
  // self-intersection avoidance for rays that leave a curve), so a strand lying closer than its
  // width to a surface would not shadow it. Every Embree ray therefore starts this far before
  // its origin: the widest curve's width, a little more, and at most the scene's size.
  float rayStart = 0;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* what) const {
    const RTCError error = rtcGetDeviceError(device);
    if (error != RTC_ERROR_NONE)
      throw std::runtime_error(std::string("Embree failed to ") + what + " (error " +
                               std::to_string(static_cast<int>(error)) + ")");
  }

  void attach(RTCGeometry geometry, Object& object, RTCFilterFunctionN occlusionFilter) {
    rtcSetGeometryUserData(geometry, &object);
    rtcSetGeometryIntersectFilterFunction(geometry, selfAndTargetFilter);
    rtcSetGeometryOccludedFilterFunction(geometry, occlusionFilter);
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(scene, geometry, object.id);
    rtcReleaseGeometry(geometry);
  }

  void addCurves(Object& object) {
    if (object.segments.empty()) return;
    const bool oriented = object.curves->hasNormals();
    RTCGeometry g = rtcNewGeometry(device, oriented ? RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BEZIER_CURVE
                                                    : RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE);
    const size_t controlPoints = object.controlPoints.size() / 4 - 1;  // less the padding
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                               object.controlPoints.data(), 0, 4 * sizeof(float), controlPoints);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT,
                               object.segmentStart.data(), 0, sizeof(uint32_t),
                               object.segmentStart.size());
    rtcSetGeometryTessellationRate(g, kRibbonTessellation);
    if (oriented)
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3,
                                 object.normals.data(), 0, 3 * sizeof(float), controlPoints);
    attach(g, object, curveOcclusionFilter);
  }

  void addSurface(Object& object) {
    if (object.vertexIndices.empty()) return;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               object.positions.data(), 0, 3 * sizeof(float),
                               (object.positions.size() - 4) / 3);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               object.vertexIndices.data(), 0, 3 * sizeof(uint32_t),
                               object.vertexIndices.size() / 3);
    attach(g, object, selfAndTargetFilter);
  }

  void occlude(std::span<const Ray> rays, std::span<Color> out, Scratch& s) const {
    s.rays.clear();
    s.states.resize(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!traceable(rays[i]) || !(rays[i].tMax > 0)) {
        out[i] = Color(traceable(rays[i]) ? 1.f : 0.f);
        continue;
      }
      initRay(s.rays.emplace_back(), rays[i], static_cast<unsigned>(i), rayStart);
      s.states[i].transmittance = Color(1);
      s.states[i].crossings.clear();
    }
    QueryContext ctx{{}, rays.data(), s.states.data(), rayStart};
    rtcInitIntersectContext(&ctx.embree);
    // Shadow rays from a grid leave nearby points toward one light, or toward directions drawn
    // at random: measured on hair (app/bench_shadow_rays), Embree's coherent streams and
    // packets (rtcOccluded1M coherent, rtcOccludedNp) gained nothing on the first and lost 10
    // to 20% on the second against tracing ray by ray, which the incoherent stream does.
    ctx.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded1M(scene, &ctx.embree, s.rays.data(), static_cast<unsigned>(s.rays.size()),
                  sizeof(RTCRay));
    for (const RTCRay& r : s.rays)
      out[r.id] = r.tfar == -kInfinity ? Color(0) : s.states[r.id].crossings.product();
  }

  void intersect(std::span<const Ray> rays, std::span<RayHit> out, Scratch& s) const {
    s.rayHits.clear();
    for (size_t i = 0; i < rays.size(); ++i) {
      out[i] = RayHit{};
      if (!traceable(rays[i]) || !(rays[i].tMax > 0)) continue;
      RTCRayHit& rh = s.rayHits.emplace_back();
      initRay(rh.ray, rays[i], static_cast<unsigned>(i), rayStart);
      rh.hit.geomID = rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    QueryContext ctx{{}, rays.data(), nullptr, rayStart};
    rtcInitIntersectContext(&ctx.embree);
    ctx.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;  // indirect paths scatter
    rtcIntersect1M(scene, &ctx.embree, s.rayHits.data(), static_cast<unsigned>(s.rayHits.size()),
                   sizeof(RTCRayHit));
    for (const RTCRayHit& rh : s.rayHits)
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
        out[rh.ray.id] = describe(rays[rh.ray.id], rh.ray.tfar - rayStart, rh.hit);
  }

  RayHit describe(const Ray& ray, float t, const RTCHit& h) const {
    const Object& object = objects[h.geomID];
    RayHit hit;
    hit.hit = true;
    hit.t = t;
    hit.P = ray.origin + t * ray.direction;
    hit.geometry = {object.id, object.element(h.primID)};
    if (object.curves) {
      describeCurve(object, ray, h, hit);
    } else {
      describeSurface(object, h, hit);
    }
    return hit;
  }

  static void describeCurve(const Object& object, const Ray& ray, const RTCHit& h, RayHit& hit) {
    const SegmentRef ref = object.segments[h.primID];
    const CurvesData& data = *object.curves;
    hit.v = (static_cast<float>(ref.segment) + ref.t(h.u)) /
            static_cast<float>(data.curve(ref.curve).segments);
    const CurveSample s =
        data.sample(ref.curve, hit.v, object.attributes->color, object.attributes->opacity);
    hit.tangent = s.T;
    hit.width = s.width;
    hit.Cs = s.Cs;
    hit.Os = s.Os;
    // The ribbon's normal: N made perpendicular to the tangent, or, for a ray-facing ribbon,
    // the part of the ray's direction across the strand.
    const auto across = [&](Vec3 d) { return d - dot(d, s.T) * s.T; };
    Vec3 n = across(s.N);
    if (!(dot(n, n) > 1e-12f * dot(s.N, s.N))) n = across(ray.direction);
    n = dot(n, n) > 0 ? normalize(n) : ray.direction;  // a ray along the tangent
    hit.Ng = hit.N = dot(n, ray.direction) > 0 ? -n : n;
  }

  static void describeSurface(const Object& object, const RTCHit& h, RayHit& hit) {
    const uint32_t* v = object.vertexIndices.data() + 3 * static_cast<size_t>(h.primID);
    const Vec3 p0 = object.vertex(v[0]), p1 = object.vertex(v[1]), p2 = object.vertex(v[2]);
    hit.Ng = normalize(cross(p1 - p0, p2 - p0));
    const PatchPiece& piece = object.pieces[object.trianglePiece[h.primID]];
    const float b1 = h.u, b2 = h.v, b0 = 1 - b1 - b2;
    const Vec2 uv0 = object.uv[v[0]], uv1 = object.uv[v[1]], uv2 = object.uv[v[2]];
    const float u = std::clamp(b0 * uv0.x + b1 * uv1.x + b2 * uv2.x, 0.f, 1.f);
    const float w = std::clamp(b0 * uv0.y + b1 * uv1.y + b2 * uv2.y, 0.f, 1.f);
    const SurfacePoint s = object.surface->evaluate(piece.patch, u, w);
    hit.N = frontNormal(*object.surface, piece.patch, piece.range, s, u, w,
                        object.attributes->reverseOrientation);
    if (!shading::isFinite(hit.N)) hit.N = hit.Ng;
    hit.Cs = s.Cs;
    hit.Os = s.Os;
  }
};

RaySceneBuilder::Source& RaySceneBuilder::source(const void* identity) {
  const auto [it, added] = objects_.try_emplace(identity, static_cast<uint32_t>(sources_.size()));
  if (added) sources_.emplace_back();
  return sources_[it->second];
}

void RaySceneBuilder::addCurves(std::shared_ptr<const CurvesData> data,
                                std::shared_ptr<const Attributes> attributes) {
  Source& s = source(data.get());
  if (s.curves) return;
  s.curves = std::move(data);
  s.attributes = std::move(attributes);
}

void RaySceneBuilder::addPatch(std::shared_ptr<const ParametricSurface> surface, int patch,
                               const ParamRange& range,
                               std::shared_ptr<const Attributes> attributes) {
  Source& s = source(surface.get());
  if (!s.surface) {
    s.surface = std::move(surface);
    s.attributes = std::move(attributes);
  }
  s.patches.push_back({patch, range});
}

RayScene::RayScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayScene::~RayScene() = default;

std::unique_ptr<RayScene> RayScene::build(std::span<const std::unique_ptr<Primitive>> roots) {
  RaySceneBuilder builder;
  for (const std::unique_ptr<Primitive>& root : roots)
    if (root) root->addToRayScene(builder);

  auto impl = std::make_unique<Impl>();
  impl->objects.resize(builder.sources_.size());
  tbb::parallel_for(size_t{0}, impl->objects.size(), [&](size_t i) {
    Object& object = impl->objects[i];
    RaySceneBuilder::Source& source = builder.sources_[i];
    object.id = static_cast<uint32_t>(i);
    object.attributes = std::move(source.attributes);
    if (source.curves) {
      object.curves = std::move(source.curves);
      object.uniformTransmission = Object::transmissionOf(object.attributes->opacity);
      convertCurves(object);
    } else {
      object.surface = std::move(source.surface);
      for (const RaySceneBuilder::Patch& p : source.patches)
        object.pieces.push_back({p.patch, p.range});
      convertSurface(object);
    }
  });
  impl->sourceObjects = std::move(builder.objects_);

  const DenormalsFlushed flushed;
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device)
    throw std::runtime_error("cannot create an Embree device (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  impl->scene = rtcNewScene(impl->device);
  // Built once and traced by every shading point: worth the slower build.
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  for (Object& object : impl->objects) {
    if (object.curves) {
      impl->addCurves(object);
    } else {
      impl->addSurface(object);
    }
  }
  rtcCommitScene(impl->scene);
  impl->check("build the scene");
  impl->rayStart = rayStart(impl->objects, sceneBound(impl->scene));
  return std::unique_ptr<RayScene>(new RayScene(std::move(impl)));
}

void RayScene::transmittance(std::span<const Ray> rays, std::span<Color> out) const {
  const DenormalsFlushed flushed;
  impl_->occlusionRays.fetch_add(rays.size(), std::memory_order_relaxed);
  Scratch& s = scratch();
  for (size_t first = 0; first < rays.size(); first += kBatch) {
    const size_t n = std::min(kBatch, rays.size() - first);
    impl_->occlude(rays.subspan(first, n), out.subspan(first, n), s);
  }
}

void RayScene::intersect(std::span<const Ray> rays, std::span<RayHit> out) const {
  const DenormalsFlushed flushed;
  impl_->intersectionRays.fetch_add(rays.size(), std::memory_order_relaxed);
  Scratch& s = scratch();
  for (size_t first = 0; first < rays.size(); first += kBatch) {
    const size_t n = std::min(kBatch, rays.size() - first);
    impl_->intersect(rays.subspan(first, n), out.subspan(first, n), s);
  }
}

uint32_t RayScene::objectCount() const {
  return static_cast<uint32_t>(impl_->objects.size());
}

uint32_t RayScene::object(const ShadingGrid& grid) const {
  const auto it = impl_->sourceObjects.find(grid.source);
  return it == impl_->sourceObjects.end() ? kNoObject : it->second;
}

const Attributes& RayScene::attributes(uint32_t object) const {
  return *impl_->objects.at(object).attributes;
}

std::vector<shading::Vec3> RayScene::triangles(uint32_t object) const {
  const Object& o = impl_->objects.at(object);
  std::vector<shading::Vec3> out;
  out.reserve(o.vertexIndices.size());
  for (uint32_t index : o.vertexIndices)
    out.push_back(o.vertex(index));
  return out;
}

float RayScene::selfDistance(uint32_t object) const {
  return kSurfaceSelfDistanceFactor * chordError(object);
}

float RayScene::chordError(uint32_t object) const {
  return impl_->objects.at(object).chordError;
}

Bound3 RayScene::bound() const {
  return sceneBound(impl_->scene);
}

RayStats RayScene::stats() const {
  return {impl_->occlusionRays.load(std::memory_order_relaxed),
          impl_->intersectionRays.load(std::memory_order_relaxed)};
}

}  // namespace reyes
