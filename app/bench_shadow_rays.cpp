// Shadow-ray benchmark: RayScene::transmittance against plain Embree, on the same rays.
//   bench_shadow_rays [--strands N] [--points N] [--threads N] [--repeats N] [--seed N]
//                     [--opacity O]
// A hairgen scalp (50K strands by default, 16 segments each) on its head sphere. Shadow rays
// leave points spread along randomly chosen strands in batches of a grid's size (16 points along
// a strand, 16 rays each), toward a key light (a disc, for soft shadows) and toward uniformly
// random directions. Each set of rays is traced
//   (a) by RayScene::transmittance: self and target rules and hair opacity in filter functions;
//   (b) by rtcOccluded1, ray by ray, and (c) by rtcOccluded1M per batch, on an Embree scene of
//       the same curves and triangles without filter functions, the rays starting past their
//       strand's own neighbourhood (tnear = the self distance) instead of ignoring it.
// Prints rays per second for each, ours / raw, and how often the answers agree. Then the same
// scene is rendered (--width x --height, --samples light and BSDF samples per point, the example
// scenes' environment and two distant lights), and the renderer's own shadow rays per second and
// per thread (its rays, as the shading stages time them) are set against the raw rate above, with
// the share of render time spent outside ray queries. With --opacity
// below 1 the hair is semi-transparent for RayScene (every strand crossed costs a filter call
// and traversal goes on), while raw Embree still stops at the first strand.
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/hair_generator.h"
#include "app/machine_info.h"
#include "reyes/curves.h"
#include "reyes/ray_scene.h"
#include "reyes/renderer.h"
#include "reyes/scene_builder.h"
#include "shading/frame.h"
#include "shading/rng.h"
#include "shading/shading_point.h"

namespace {

using shading::Color;
using shading::Ray;
using shading::Vec3;
using Clock = std::chrono::steady_clock;

constexpr int kPointsPerGrid = 16;
constexpr int kRaysPerPoint = 16;
constexpr size_t kGridRays = kPointsPerGrid * kRaysPerPoint;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "bench_shadow_rays: %s\n", message.c_str());
  std::exit(1);
}

struct Options {
  int strands = 50000;
  int points = 65536;  // shading points, in grids of kPointsPerGrid
  int threads = 1;
  int repeats = 5;
  uint64_t seed = 1;
  float opacity = 1;
  int width = 640, height = 360, samples = 4;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 < argc &&
        (a == "--strands" || a == "--points" || a == "--threads" || a == "--repeats" ||
         a == "--seed" || a == "--width" || a == "--height" || a == "--samples")) {
      const long value = std::strtol(argv[++i], nullptr, 10);
      if (value <= 0) fail("bad value for " + a);
      if (a == "--strands") o.strands = static_cast<int>(value);
      if (a == "--points") o.points = static_cast<int>(value);
      if (a == "--threads") o.threads = static_cast<int>(value);
      if (a == "--repeats") o.repeats = static_cast<int>(value);
      if (a == "--seed") o.seed = static_cast<uint64_t>(value);
      if (a == "--width") o.width = static_cast<int>(value);
      if (a == "--height") o.height = static_cast<int>(value);
      if (a == "--samples") o.samples = static_cast<int>(value);
    } else if (i + 1 < argc && a == "--opacity") {
      o.opacity = std::strtof(argv[++i], nullptr);
      if (!(o.opacity > 0 && o.opacity <= 1)) fail("--opacity must be in (0, 1]");
    } else {
      std::fprintf(stderr,
                   "usage: bench_shadow_rays [--strands N] [--points N] [--threads N] "
                   "[--repeats N] [--seed N] [--opacity O] [--width W] [--height H] "
                   "[--samples N]\n");
      std::exit(a == "--help" || a == "-h" ? 0 : 2);
    }
  }
  return o;
}

double seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Plain Embree: the same flat Bezier curves (4 quads per segment, as Embree does by default)
// and the RayScene's own triangles, with no filter function.
class RawScene {
 public:
  RawScene(const reyes::CurvesData& curves, const reyes::RayScene& rays) {
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    for (size_t c = 0; c < curves.curveCount(); ++c)
      for (uint32_t s = 0; s < curves.curve(c).segments; ++s) {
        const auto p = curves.segment(c, s);
        const auto w = curves.segmentWidth(c, s);
        // Segments of a curve share their end points, as the RayScene's do.
        const bool shared = s > 0;
        if (!shared)
          start_.push_back(static_cast<uint32_t>(controlPoints_.size() / 4));
        else
          start_.push_back(static_cast<uint32_t>(controlPoints_.size() / 4 - 1));
        for (int k = shared ? 1 : 0; k < 4; ++k)
          controlPoints_.insert(controlPoints_.end(),
                                {p[k].x, p[k].y, p[k].z, std::max(w[k], 0.f) / 2});
      }
    controlPoints_.insert(controlPoints_.end(), 4, 0.f);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                               controlPoints_.data(), 0, 16, controlPoints_.size() / 4 - 1);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, start_.data(), 0, 4,
                               start_.size());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    for (uint32_t object = 0; object < rays.objectCount(); ++object) {
      const std::vector<Vec3> t = rays.triangles(object);
      if (t.empty()) continue;
      auto& vertices = triangles_.emplace_back();
      for (const Vec3& v : t)
        vertices.insert(vertices.end(), {v.x, v.y, v.z});
      vertices.insert(vertices.end(), 4, 0.f);
      auto& indices = indices_.emplace_back(t.size());
      for (uint32_t i = 0; i < indices.size(); ++i)
        indices[i] = i;
      RTCGeometry m = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetSharedGeometryBuffer(m, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices.data(),
                                 0, 12, t.size());
      rtcSetSharedGeometryBuffer(m, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(), 0,
                                 12, t.size() / 3);
      rtcCommitGeometry(m);
      rtcAttachGeometry(scene_, m);
      rtcReleaseGeometry(m);
    }
    rtcCommitScene(scene_);
    if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) fail("Embree failed to build the raw scene");
  }
  ~RawScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  RTCScene scene() const { return scene_; }
  size_t segments() const { return start_.size(); }

 private:
  RTCDevice device_;
  RTCScene scene_;
  std::vector<float> controlPoints_;
  std::vector<uint32_t> start_;
  std::vector<std::vector<float>> triangles_;
  std::vector<std::vector<uint32_t>> indices_;
};

RTCRay rawRay(const Ray& r) {
  RTCRay e;
  e.org_x = r.origin.x, e.org_y = r.origin.y, e.org_z = r.origin.z;
  e.dir_x = r.direction.x, e.dir_y = r.direction.y, e.dir_z = r.direction.z;
  // Past the strand's own neighbourhood, which raw Embree cannot tell from other strands.
  e.tnear = std::min(r.selfDistance, r.tMax);
  e.tfar = r.tMax;
  e.time = 0;
  e.mask = ~0u;
  e.id = 0;
  e.flags = 0;
  return e;
}

// Shadow rays from points along strands, one grid's worth after another.
struct RaySet {
  std::string name;
  std::vector<Ray> rays;
};

struct Result {
  double seconds = 0;
  std::vector<uint8_t> blocked;  // per ray
};

// Runs `traceGrid` over every grid of `rays`, in parallel, `repeats` times, and keeps the
// fastest run: the machine is shared, and the fastest is the least disturbed.
Result run(const std::vector<Ray>& rays, int repeats,
           const std::function<void(size_t first, size_t count, uint8_t* blocked)>& traceGrid) {
  Result result;
  result.blocked.resize(rays.size());
  result.seconds = std::numeric_limits<double>::infinity();
  const size_t grids = rays.size() / kGridRays;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    tbb::parallel_for(size_t{0}, grids, [&](size_t g) {
      // Embree expects flush-to-zero and denormals-are-zero in the threads that trace.
      _mm_setcsr(_mm_getcsr() | 0x8040);
      traceGrid(g * kGridRays, kGridRays, result.blocked.data() + g * kGridRays);
    });
    result.seconds = std::min(result.seconds, seconds(start));
  }
  return result;
}

// Renders the scene and reports the renderer's shadow-ray rate against `rawRate` (rays per second
// and thread of raw Embree toward the key light).
void renderScene(const std::string& text, const Options& options, double rawRate) {
  const reyes::OptionOverrides overrides = [&](reyes::Camera& c, reyes::RenderOptions& o) {
    c.xResolution = options.width;
    c.yResolution = options.height;
    o.shadingSamples = options.samples;
    o.threads = options.threads;
    o.seed = options.seed;
  };
  reyes::Scene scene;
  reyes::rib::Diagnostics diag;
  if (!reyes::loadSceneFromString(text, "scalp.rib", scene, diag, overrides))
    fail("the scene has errors:\n" + diag.str());
  reyes::RenderStats stats;
  const auto start = Clock::now();
  reyes::render(scene, stats);
  const double wall = seconds(start);
  const shading::LightingStats& l = stats.shading.lighting;
  const double threadSeconds = wall * stats.threads;
  const double raySeconds = l.shadowRaySeconds + l.indirectRaySeconds;
  const double renderRate = static_cast<double>(l.shadowRays) / l.shadowRaySeconds;
  std::printf("\nrender %dx%d, %d light + %d BSDF samples per point, %d threads: %.2f s wall\n",
              options.width, options.height, options.samples, options.samples, stats.threads, wall);
  std::printf(
      "  %llu shading points, %llu shadow rays: %.3f M rays/s per thread = %.0f%% of raw "
      "rtcOccluded1 toward the key light (%.3f)\n",
      static_cast<unsigned long long>(stats.shading.shadingPoints),
      static_cast<unsigned long long>(l.shadowRays), renderRate * 1e-6, 100 * renderRate / rawRate,
      rawRate * 1e-6);
  std::printf(
      "  thread time %.2f s: ray queries %.2f s (%.0f%%), outside ray queries %.0f%% "
      "(shade %.2f s of which not rays %.2f s; dice %.2f, hide %.2f, filter %.2f, "
      "BVH %.2f)\n",
      threadSeconds, raySeconds, 100 * raySeconds / threadSeconds,
      100 * (1 - raySeconds / threadSeconds), stats.shadeSeconds, stats.shadeSeconds - raySeconds,
      stats.diceSeconds, stats.hideSeconds, stats.filterSeconds, stats.bvhBuildSeconds);
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism, options.threads);

  app::HairParams params = app::HairParams::defaultsFor(app::HairStyle::Scalp);
  params.strands = options.strands;
  params.segments = 16;
  params.seed = 7;
  std::ostringstream rib;
  if (!app::writeHairRib(rib, params, {})) fail("cannot write the scene");
  std::string text = rib.str();
  if (options.opacity < 1) {
    const size_t world = text.find("WorldBegin\n");
    if (world == std::string::npos) fail("no WorldBegin in the scene");
    const std::string o = std::to_string(options.opacity);
    text.insert(world + 11, "Opacity [" + o + " " + o + " " + o + "]\n");
  }
  reyes::Scene scene;
  reyes::rib::Diagnostics diag;
  auto start = Clock::now();
  if (!reyes::loadSceneFromString(text, "scalp.rib", scene, diag))
    fail("the scene has errors:\n" + diag.str());
  const double parseSeconds = seconds(start);
  start = Clock::now();
  const std::unique_ptr<reyes::RayScene> rays = reyes::RayScene::build(scene.primitives);
  const double buildSeconds = seconds(start);

  const reyes::CurvesPrimitive* hair = nullptr;
  for (const auto& p : scene.primitives)
    if (const auto* c = dynamic_cast<const reyes::CurvesPrimitive*>(p.get())) hair = c;
  if (!hair) fail("no Curves in the scene");
  const reyes::CurvesData& curves = *hair->data();
  reyes::ShadingGrid probe;
  probe.source = &curves;
  const uint32_t hairObject = rays->object(probe);

  start = Clock::now();
  const RawScene raw(curves, *rays);
  const double rawBuildSeconds = seconds(start);

  // The key light of the example scenes, from the upper left, as a disc 6 units away.
  const shading::Matrix4& worldToCamera = scene.camera.worldToCamera;
  const Vec3 keyDirection = shading::normalize(worldToCamera.transformVector({-1, 1.4f, -1.2f}));
  const Vec3 keyCentre = worldToCamera.transformPoint({0, 0, 0}) + 6 * keyDirection;
  const shading::Frame keyFrame = shading::Frame::fromX(keyDirection);
  constexpr float kKeyRadius = 0.5f;

  RaySet toKey{"key light", {}}, random{"random directions", {}};
  shading::Pcg32 rng(options.seed, 0);
  const int grids = std::max(1, options.points / kPointsPerGrid);
  for (int g = 0; g < grids; ++g) {
    const auto curve = static_cast<size_t>(rng.nextUint() % curves.curveCount());
    const float v0 = 0.9f * rng.nextFloat();
    for (int k = 0; k < kPointsPerGrid; ++k) {
      const float v = v0 + 0.1f * (k + 0.5f) / kPointsPerGrid;
      const reyes::CurveSample s = curves.sample(curve, v, Color(1), Color(1));
      const shading::GeometryRef self{hairObject, curves.curve(curve).requestIndex};
      for (int j = 0; j < kRaysPerPoint; ++j) {
        const float r = kKeyRadius * std::sqrt(rng.nextFloat());
        const float phi = shading::kTwoPi * rng.nextFloat();
        const Vec3 onLight =
            keyCentre + keyFrame.fromLocal({0, r * std::cos(phi), r * std::sin(phi)});
        Ray key;
        key.origin = s.P;
        key.direction = shading::normalize(onLight - s.P);
        key.tMax = shading::length(onLight - s.P);
        key.self = self;
        key.selfDistance = shading::fibreSelfDistance(s.T, s.width, key.direction);
        toKey.rays.push_back(key);

        const float z = 1 - 2 * rng.nextFloat(), a = shading::kTwoPi * rng.nextFloat();
        const float sz = std::sqrt(std::max(0.f, 1 - z * z));
        Ray any = key;
        any.direction = {sz * std::cos(a), sz * std::sin(a), z};
        any.tMax = std::numeric_limits<float>::infinity();
        any.selfDistance = shading::fibreSelfDistance(s.T, s.width, any.direction);
        random.rays.push_back(any);
      }
    }
  }

  std::printf(
      "Shadow-ray benchmark: hairgen scalp, %d strands x %d segments (%zu Embree "
      "segments), head sphere\n",
      params.strands, params.segments, raw.segments());
  std::printf("machine: %s\n", app::machineDescription().c_str());
  std::printf("threads: %d; batches of %zu rays (%d points x %d rays); hair opacity %g\n",
              options.threads, kGridRays, kPointsPerGrid, kRaysPerPoint, options.opacity);
  std::printf("parse %.2f s, RayScene::build %.2f s, raw Embree build %.2f s\n\n", parseSeconds,
              buildSeconds, rawBuildSeconds);
  std::printf("%-18s %10s %14s %14s %14s %9s %9s %8s\n", "rays", "count", "ours Mrays/s",
              "raw 1 Mrays/s", "raw 1M Mrays/s", "ours/1", "ours/1M", "agree");

  double rawKeyRate = 0;  // raw rtcOccluded1 toward the key light, rays per second and thread
  for (const RaySet* set : {&toKey, &random}) {
    const std::vector<Ray>& rs = set->rays;
    const Result ours = run(rs, options.repeats, [&](size_t first, size_t n, uint8_t* blocked) {
      Color out[kGridRays];
      rays->transmittance({rs.data() + first, n}, {out, n});
      for (size_t i = 0; i < n; ++i)
        blocked[i] = out[i].maxComponent() < 0.5f;
    });
    const Result single = run(rs, options.repeats, [&](size_t first, size_t n, uint8_t* blocked) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (size_t i = 0; i < n; ++i) {
        RTCRay r = rawRay(rs[first + i]);
        rtcOccluded1(raw.scene(), &context, &r);
        blocked[i] = r.tfar == -std::numeric_limits<float>::infinity();
      }
    });
    const Result stream = run(rs, options.repeats, [&](size_t first, size_t n, uint8_t* blocked) {
      RTCRay batch[kGridRays];
      for (size_t i = 0; i < n; ++i)
        batch[i] = rawRay(rs[first + i]);
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      rtcOccluded1M(raw.scene(), &context, batch, static_cast<unsigned>(n), sizeof(RTCRay));
      for (size_t i = 0; i < n; ++i)
        blocked[i] = batch[i].tfar == -std::numeric_limits<float>::infinity();
    });
    size_t agree = 0, blockedCount = 0;
    for (size_t i = 0; i < rs.size(); ++i) {
      agree += ours.blocked[i] == single.blocked[i];
      blockedCount += ours.blocked[i];
    }
    const double n = static_cast<double>(rs.size());
    const double oursRate = n / ours.seconds, singleRate = n / single.seconds,
                 streamRate = n / stream.seconds;
    std::printf("%-18s %10zu %14.3f %14.3f %14.3f %8.0f%% %8.0f%% %7.2f%%\n", set->name.c_str(),
                rs.size(), oursRate * 1e-6, singleRate * 1e-6, streamRate * 1e-6,
                100 * oursRate / singleRate, 100 * oursRate / streamRate, 100 * agree / n);
    std::printf("%-18s %.1f%% of rays blocked\n", "", 100 * blockedCount / n);
    if (set == &toKey) rawKeyRate = singleRate / options.threads;
  }
  renderScene(text, options, rawKeyRate);
  return 0;
}
