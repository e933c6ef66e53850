#include "shading/path_tracing.h"

#include <algorithm>
#include <vector>

#include "shading/low_discrepancy.h"
#include "shading/timing.h"

namespace shading {
namespace {

enum class PathPattern : uint64_t { Lobe = 11, Direction, Roulette };

// The pattern of one use at one bounce of a point's paths: the point's paths are the samples of
// the pattern, so their first bounces are stratified together.
uint64_t pathPatternSeed(uint64_t pointSeed, int bounce, PathPattern pattern) {
  return mixBits(pointSeed ^
                 mixBits(static_cast<uint64_t>(bounce) * 0x100 + static_cast<uint64_t>(pattern)));
}

struct Path {
  uint32_t owner;    // index of the shading point the path started from
  uint32_t index;    // which of the point's paths
  uint64_t seed;     // the starting point's sampleSeed
  Color throughput;  // product of value / pdf (and roulette) so far
};

class PathBatch {
 public:
  PathBatch(const RayQuery& rays, SceneShading& scene, const IndirectLightingOptions& options,
            LightingStats& stats)
      : rays_(rays), scene_(scene), options_(options), stats_(stats) {}

  void run(std::span<const ShadingPoint> points, std::span<Color> radiance) {
    const int pathsPerPoint = std::max(options_.paths, 0);
    paths_.clear();
    vertices_.clear();
    for (size_t i = 0; i < points.size(); ++i) {
      if (!points[i].bsdf) continue;
      for (int m = 0; m < pathsPerPoint; ++m) {
        paths_.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(m), points[i].sampleSeed,
                          Color(1.0f)});
        vertices_.push_back(points[i]);
      }
    }
    const float perPath = pathsPerPoint > 0 ? 1.0f / static_cast<float>(pathsPerPoint) : 0.0f;
    for (int bounce = 1; bounce < options_.maxDepth && !paths_.empty(); ++bounce) {
      extend(bounce);
      lightVertices(bounce, perPath, radiance);
    }
  }

 private:
  // Draws each path's next direction and traces it; paths that end are dropped.
  void extend(int bounce) {
    rayBatch_.clear();
    size_t kept = 0;
    for (size_t k = 0; k < paths_.size(); ++k) {
      Path path = paths_[k];
      const ShadingPoint& v = vertices_[k];
      const ScatteringSample s = v.bsdf->sample(
          stratified1D(path.index, pathPatternSeed(path.seed, bounce, PathPattern::Lobe)),
          stratified2D(path.index, pathPatternSeed(path.seed, bounce, PathPattern::Direction)));
      if (!(s.pdf > 0) || s.value.isBlack()) continue;
      path.throughput = path.throughput * s.value / s.pdf;
      if (!path.throughput.isFinite()) {
        ++stats_.nonfiniteSamples;
        continue;
      }
      if (bounce > options_.rouletteDepth && !survivesRoulette(path, bounce)) continue;
      rayBatch_.push_back(spawnRay(v, s.wi, std::numeric_limits<float>::infinity()));
      paths_[kept] = path;
      ++kept;
    }
    paths_.resize(kept);

    auto start = Clock::now();
    hits_.resize(rayBatch_.size());
    rays_.intersect(rayBatch_, hits_);
    stats_.indirectRays += rayBatch_.size();
    stats_.indirectRaySeconds += secondsSince(start);

    start = Clock::now();
    vertices_.assign(rayBatch_.size(), ShadingPoint{});
    scene_.shadeHits(rayBatch_, hits_, vertices_);
    stats_.hitShadingSeconds += secondsSince(start);
    kept = 0;
    for (size_t k = 0; k < paths_.size(); ++k) {
      if (!hits_[k].hit || !vertices_[k].bsdf) continue;
      vertices_[k].sampleSeed = mixBits(paths_[k].seed ^ mixBits(paths_[k].index * 64 + bounce));
      paths_[kept] = paths_[k];
      vertices_[kept] = vertices_[k];
      ++kept;
    }
    paths_.resize(kept);
    vertices_.resize(kept);
  }

  bool survivesRoulette(Path& path, int bounce) const {
    const float q = std::min(1.0f, path.throughput.maxComponent());
    if (q >= 1.0f) return true;
    const float u =
        stratified1D(path.index, pathPatternSeed(path.seed, bounce, PathPattern::Roulette));
    if (u >= q) return false;
    path.throughput = path.throughput / q;
    return true;
  }

  void lightVertices(int, float perPath, std::span<Color> radiance) {
    direct_.assign(vertices_.size(), Color{});
    addDirectLighting(vertices_, rays_, options_.vertexLighting, direct_, stats_);
    for (size_t k = 0; k < paths_.size(); ++k) {
      const Color c = paths_[k].throughput * direct_[k] * perPath;
      if (!c.isFinite()) {
        ++stats_.nonfiniteSamples;
        continue;
      }
      radiance[paths_[k].owner] += c;
    }
  }

  const RayQuery& rays_;
  SceneShading& scene_;
  const IndirectLightingOptions& options_;
  LightingStats& stats_;
  std::vector<Path> paths_;
  std::vector<ShadingPoint> vertices_;
  std::vector<Ray> rayBatch_;
  std::vector<RayHit> hits_;
  std::vector<Color> direct_;
};

}  // namespace

void addIndirectLighting(std::span<const ShadingPoint> points, const RayQuery& rays,
                         SceneShading& scene, const IndirectLightingOptions& options,
                         std::span<Color> radiance, LightingStats& stats) {
  if (options.maxDepth <= 1 || options.paths <= 0) return;
  PathBatch(rays, scene, options, stats).run(points, radiance);
}

}  // namespace shading
