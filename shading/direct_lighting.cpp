#include "shading/direct_lighting.h"

#include <algorithm>
#include <vector>

#include "shading/lights.h"
#include "shading/low_discrepancy.h"
#include "shading/sampling.h"
#include "shading/timing.h"

namespace shading {
namespace {

// Seeds of a point's sample patterns, one per use.
enum class Pattern : uint64_t { LightChoice = 1, LightDirection, BsdfLobe, BsdfDirection };

uint64_t patternSeed(uint64_t pointSeed, Pattern pattern) {
  return mixBits(pointSeed ^ (static_cast<uint64_t>(pattern) * 0x9e3779b97f4a7c15ULL));
}

// Bounds the samples held at once, so that many samples per point need no more memory than a
// few grids' worth.
constexpr size_t kMaxSamplesPerBatch = 1 << 15;

// The unoccluded contributions of a batch and the shadow rays that decide them.
struct PendingSamples {
  std::vector<Ray> rays;
  std::vector<Color> contributions;
  std::vector<uint32_t> points;
  std::vector<Color> transmittance;

  void add(uint32_t point, Color contribution, const Ray& ray, LightingStats& stats) {
    if (!contribution.isFinite()) {
      ++stats.nonfiniteSamples;
      return;
    }
    if (contribution.isBlack()) return;
    rays.push_back(ray);
    contributions.push_back(contribution);
    points.push_back(point);
  }
  void clear() {
    rays.clear();
    contributions.clear();
    points.clear();
  }
};

class DirectLightingBatch {
 public:
  DirectLightingBatch(std::span<const ShadingPoint> points, const RayQuery& rays,
                      const DirectLightingOptions& options, LightingStats& stats)
      : points_(points),
        rays_(rays),
        stats_(stats),
        mis_(options.strategy == LightingStrategy::Mis) {
    const int n = std::max(options.samples, 0);
    lightSamples_ = options.strategy == LightingStrategy::Bsdf ? 0 : n;
    bsdfSamples_ = options.strategy == LightingStrategy::Light ? 0 : n;
  }

  void run(std::span<Color> radiance) {
    const size_t perPoint = std::max<size_t>(1, lightSamples_ + bsdfSamples_);
    const size_t chunk = std::max<size_t>(1, kMaxSamplesPerBatch / perPoint);
    for (size_t first = 0; first < points_.size(); first += chunk) {
      const size_t last = std::min(points_.size(), first + chunk);
      pending_.clear();
      auto start = Clock::now();
      drawLightSamples(first, last);
      stats_.sampleLightsSeconds += secondsSince(start);
      start = Clock::now();
      evaluateBsdfAtLightSamples(first);
      stats_.evalBsdfSeconds += secondsSince(start);
      start = Clock::now();
      addLightSampleContributions(first);
      stats_.sampleLightsSeconds += secondsSince(start);
      start = Clock::now();
      for (size_t i = first; i < last; ++i)
        addBsdfSamples(i);
      stats_.sampleBsdfSeconds += secondsSince(start);
      traceShadowRays(radiance);
    }
  }

 private:
  bool lit(const ShadingPoint& p) const { return p.bsdf && p.lights && !p.lights->empty(); }

  // The light samples of points [first, last), point after point: those of point first + j are
  // samples_[sampleStart_[j] .. sampleStart_[j + 1]).
  void drawLightSamples(size_t first, size_t last) {
    samples_.clear();
    directions_.clear();
    sampleStart_.clear();
    for (size_t i = first; i < last; ++i) {
      sampleStart_.push_back(static_cast<uint32_t>(samples_.size()));
      if (lit(points_[i])) drawLightSamples(points_[i]);
    }
    sampleStart_.push_back(static_cast<uint32_t>(samples_.size()));
  }

  void drawLightSamples(const ShadingPoint& p) {
    addDeltaLights(p);
    const int count = p.lights->sampledLights().empty() ? 0 : lightSamples_;
    const float perSample = count > 0 ? 1.0f / static_cast<float>(count) : 1.0f;
    uChoice_.resize(count);
    u_.resize(count);
    const StratifiedPattern1D choice(patternSeed(p.sampleSeed, Pattern::LightChoice));
    const StratifiedPattern2D direction(patternSeed(p.sampleSeed, Pattern::LightDirection));
    for (int j = 0; j < count; ++j) {
      uChoice_[j] = choice(static_cast<uint32_t>(j));
      u_[j] = direction(static_cast<uint32_t>(j));
    }
    drawnLights_.resize(count);
    drawn_.resize(count);
    p.lights->sample(p.P, uChoice_, u_, drawnLights_, drawn_);
    for (int j = 0; j < count; ++j) {
      const LightSample& s = drawn_[j];
      if (!drawnLights_[j] || !(s.pdf > 0) || s.Li.isBlack()) continue;
      // A point of an emitter may sample its own neighbourhood, which its rays pass over.
      if (!p.isFibre() && s.distance < p.selfDistance) continue;
      samples_.push_back({drawnLights_[j], s, perSample});
      directions_.push_back(s.wi);
    }
    stats_.lightSamples += p.lights->deltaLights().size() + static_cast<size_t>(count);
  }

  // Each point's BSDF at all of its light samples, in one call.
  void evaluateBsdfAtLightSamples(size_t first) {
    scattering_.resize(directions_.size());
    const std::span<const Vec3> directions(directions_);
    const std::span<Scattering> scattering(scattering_);
    for (size_t j = 0; j + 1 < sampleStart_.size(); ++j) {
      const size_t begin = sampleStart_[j], count = sampleStart_[j + 1] - begin;
      if (count > 0)
        points_[first + j].bsdf->eval(directions.subspan(begin, count),
                                      scattering.subspan(begin, count));
    }
  }

  void addLightSampleContributions(size_t first) {
    for (size_t j = 0; j + 1 < sampleStart_.size(); ++j) {
      const ShadingPoint& p = points_[first + j];
      for (size_t k = sampleStart_[j]; k < sampleStart_[j + 1]; ++k) {
        const auto& [light, s, scale] = samples_[k];
        // s.pdf includes the probability of choosing the light.
        const float weight =
            light->isDelta() || !mis_ ? 1.0f : powerHeuristic(s.pdf, scattering_[k].pdf);
        const Color c = scattering_[k].value * s.Li * (weight * scale / s.pdf);
        pending_.add(static_cast<uint32_t>(first + j), c,
                     spawnRayTo(p, s.wi, s.distance, kShadowRayReach, light->object()), stats_);
      }
    }
  }

  // A delta light's direction is fixed, so one sample gives its light exactly, whatever the
  // strategy (and BSDF samples cannot reach it).
  void addDeltaLights(const ShadingPoint& p) {
    for (const Light* light : p.lights->deltaLights()) {
      const LightSample s = light->sample(p.P, {0.5f, 0.5f});
      if (!(s.pdf > 0) || s.Li.isBlack()) continue;
      samples_.push_back({light, s, 1.0f});
      directions_.push_back(s.wi);
    }
  }

  void addBsdfSamples(size_t index) {
    const ShadingPoint& p = points_[index];
    // BSDF samples find area and environment lights only.
    if (!lit(p) || bsdfSamples_ == 0 || p.lights->sampledLights().empty()) return;
    stats_.bsdfSamples += bsdfSamples_;
    const float perSample = 1.0f / static_cast<float>(bsdfSamples_);
    const StratifiedPattern1D lobe(patternSeed(p.sampleSeed, Pattern::BsdfLobe));
    const StratifiedPattern2D direction(patternSeed(p.sampleSeed, Pattern::BsdfDirection));
    for (int k = 0; k < bsdfSamples_; ++k) {
      const auto u = static_cast<uint32_t>(k);
      const ScatteringSample s = p.bsdf->sample(lobe(u), direction(u));
      if (!(s.pdf > 0) || s.value.isBlack()) continue;
      // The light is looked for where the shadow ray goes, past the point's own surface: a point
      // of an emitter would otherwise find itself there, where its light samples cannot be.
      Ray ray = spawnRay(p, s.wi, 0);
      const float tMin = p.isFibre() ? 0.0f : ray.selfDistance;
      const LightSet::Emission e = p.lights->emission(ray.origin, s.wi, tMin);
      if (!e.light || e.hit.Le.isBlack()) continue;
      const float weight = mis_ ? powerHeuristic(s.pdf, e.hit.pdf) : 1.0f;
      const Color c = s.value * e.hit.Le * (weight * perSample / s.pdf);
      ray.tMax = e.hit.distance * kShadowRayReach;
      ray.target = e.light->object();
      pending_.add(static_cast<uint32_t>(index), c, ray, stats_);
    }
  }

  void traceShadowRays(std::span<Color> radiance) {
    const auto start = Clock::now();
    pending_.transmittance.resize(pending_.rays.size());
    rays_.transmittance(pending_.rays, pending_.transmittance);
    stats_.shadowRays += pending_.rays.size();
    stats_.shadowRaySeconds += secondsSince(start);
    for (size_t k = 0; k < pending_.rays.size(); ++k)
      radiance[pending_.points[k]] += pending_.contributions[k] * pending_.transmittance[k];
  }

  // Shadow rays stop short of the sampled point on the light, which lies on its surface.
  static constexpr float kShadowRayReach = 1.0f - 1e-4f;

  struct DrawnLightSample {
    const Light* light;
    LightSample sample;
    float scale;  // 1/N for one of N samples; 1 for a delta light added once
  };

  std::span<const ShadingPoint> points_;
  const RayQuery& rays_;
  LightingStats& stats_;
  bool mis_;
  int lightSamples_ = 0, bsdfSamples_ = 0;
  std::vector<float> uChoice_;  // one point's sample patterns, and what LightSet drew with them
  std::vector<Vec2> u_;
  std::vector<const Light*> drawnLights_;
  std::vector<LightSample> drawn_;
  std::vector<DrawnLightSample> samples_;
  std::vector<uint32_t> sampleStart_;
  std::vector<Vec3> directions_;
  std::vector<Scattering> scattering_;
  PendingSamples pending_;
};

}  // namespace

LightingStats& LightingStats::operator+=(const LightingStats& o) {
  lightSamples += o.lightSamples;
  bsdfSamples += o.bsdfSamples;
  shadowRays += o.shadowRays;
  indirectRays += o.indirectRays;
  nonfiniteSamples += o.nonfiniteSamples;
  sampleLightsSeconds += o.sampleLightsSeconds;
  sampleBsdfSeconds += o.sampleBsdfSeconds;
  evalBsdfSeconds += o.evalBsdfSeconds;
  shadowRaySeconds += o.shadowRaySeconds;
  indirectRaySeconds += o.indirectRaySeconds;
  hitShadingSeconds += o.hitShadingSeconds;
  return *this;
}

void addDirectLighting(std::span<const ShadingPoint> points, const RayQuery& rays,
                       const DirectLightingOptions& options, std::span<Color> radiance,
                       LightingStats& stats) {
  DirectLightingBatch(points, rays, options, stats).run(radiance);
}

}  // namespace shading
