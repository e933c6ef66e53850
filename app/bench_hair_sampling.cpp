// Measures the per-sample cost of the hair BSDF on one thread:
//  - ISHair sample (direction, f and mixture pdf) against uniform-sphere sample (direction, f);
//  - eval (f and pdf, as a light sample needs for MIS);
//  - reusing a point's constants over 64 samples against recomputing them for every sample.
// Prints a table; figures are nanoseconds per sample, the best of several repetitions.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "app/machine_info.h"
#include "hair/hair_bsdf.h"
#include "shading/rng.h"

namespace {

using hair::HairBsdf;
using hair::HairPoint;
using shading::Color;
using shading::Vec2;
using shading::Vec3;

constexpr int kPoints = 4096;
constexpr int kSamplesPerPoint = 64;
constexpr int kRepetitions = 7;

struct Workload {
  std::vector<Vec3> wo;
  std::vector<Color> cs;
  std::vector<uint32_t> strand;
  std::vector<float> uLobe;
  std::vector<Vec2> u;
  std::vector<Vec3> wi;  // arbitrary incident directions, as light samples would give
};

Workload makeWorkload() {
  shading::Pcg32 rng(7, 11);
  Workload w;
  for (int i = 0; i < kPoints; ++i) {
    const float thetaO = shading::radians(170 * rng.nextFloat() - 85);
    w.wo.push_back(hair::fibreDirection(thetaO, 0));
    w.cs.push_back({0.3f + 0.5f * rng.nextFloat(), 0.25f, 0.1f});
    w.strand.push_back(rng.nextUint());
  }
  for (int s = 0; s < kPoints * kSamplesPerPoint; ++s) {
    w.uLobe.push_back(rng.nextFloat());
    w.u.push_back({rng.nextFloat(), rng.nextFloat()});
    const Vec2 d{rng.nextFloat(), rng.nextFloat()};
    w.wi.push_back(hair::fibreDirection(std::asin(2 * d.x - 1), shading::kTwoPi * d.y));
  }
  return w;
}

// Best time per sample in nanoseconds over kRepetitions runs of `run`, which does
// kPoints * kSamplesPerPoint samples and returns a checksum that keeps the work alive.
double nanosecondsPerSample(const std::function<float()>& run, double& checksum) {
  double best = 1e30;
  for (int r = 0; r < kRepetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    checksum += run();
    const std::chrono::duration<double, std::nano> elapsed =
        std::chrono::steady_clock::now() - start;
    best = std::min(best, elapsed.count() / (kPoints * kSamplesPerPoint));
  }
  return best;
}

// Per-point constants prepared once and reused by every sample of the point.
float sampleReusingPoints(const HairBsdf& bsdf, const Workload& w) {
  float sum = 0;
  for (int i = 0; i < kPoints; ++i) {
    const HairPoint p = bsdf.prepare(w.wo[i], w.cs[i], w.strand[i]);
    for (int s = i * kSamplesPerPoint; s < (i + 1) * kSamplesPerPoint; ++s)
      sum += bsdf.sample(p, w.uLobe[s], w.u[s]).weight.g;
  }
  return sum;
}

// The same samples, with the per-point constants recomputed for every one of them.
float sampleRecomputingPoints(const HairBsdf& bsdf, const Workload& w) {
  float sum = 0;
  for (int i = 0; i < kPoints; ++i) {
    for (int s = i * kSamplesPerPoint; s < (i + 1) * kSamplesPerPoint; ++s) {
      const HairPoint p = bsdf.prepare(w.wo[i], w.cs[i], w.strand[i]);
      sum += bsdf.sample(p, w.uLobe[s], w.u[s]).weight.g;
    }
  }
  return sum;
}

float evalReusingPoints(const HairBsdf& bsdf, const Workload& w) {
  float sum = 0;
  for (int i = 0; i < kPoints; ++i) {
    const HairPoint p = bsdf.prepare(w.wo[i], w.cs[i], w.strand[i]);
    for (int s = i * kSamplesPerPoint; s < (i + 1) * kSamplesPerPoint; ++s) {
      const shading::BsdfValue v = bsdf.eval(p, w.wi[s]);
      sum += v.f.g + v.pdf;
    }
  }
  return sum;
}

float evalRecomputingPoints(const HairBsdf& bsdf, const Workload& w) {
  float sum = 0;
  for (int i = 0; i < kPoints; ++i) {
    for (int s = i * kSamplesPerPoint; s < (i + 1) * kSamplesPerPoint; ++s) {
      const HairPoint p = bsdf.prepare(w.wo[i], w.cs[i], w.strand[i]);
      const shading::BsdfValue v = bsdf.eval(p, w.wi[s]);
      sum += v.f.g + v.pdf;
    }
  }
  return sum;
}

}  // namespace

int main() {
  const Workload w = makeWorkload();
  const HairBsdf importance({}, shading::BsdfSampling::Importance);
  const HairBsdf uniform({}, shading::BsdfSampling::Uniform);
  double checksum = 0;
  const auto time = [&](float (*f)(const HairBsdf&, const Workload&), const HairBsdf& b) {
    return nanosecondsPerSample([&] { return f(b, w); }, checksum);
  };

  const double isReuse = time(sampleReusingPoints, importance);
  const double isRecompute = time(sampleRecomputingPoints, importance);
  const double uniReuse = time(sampleReusingPoints, uniform);
  const double uniRecompute = time(sampleRecomputingPoints, uniform);
  const double evalReuse = time(evalReusingPoints, importance);
  const double evalRecompute = time(evalRecomputingPoints, importance);

  std::printf("hair BSDF per-sample cost, one thread, %d points x %d samples, best of %d\n",
              kPoints, kSamplesPerPoint, kRepetitions);
  std::printf("machine: %s\n\n", app::machineDescription().c_str());
  std::printf("%-44s %12s %14s %9s\n", "operation", "reuse ns", "recompute ns", "ratio");
  const auto row = [](const char* name, double reuse, double recompute) {
    std::printf("%-44s %12.1f %14.1f %8.2fx\n", name, reuse, recompute, recompute / reuse);
  };
  row("ISHair sample (direction + f + mixture pdf)", isReuse, isRecompute);
  row("uniform sample (direction + f)", uniReuse, uniRecompute);
  row("eval at a light direction (f + mixture pdf)", evalReuse, evalRecompute);
  std::printf("\nISHair / uniform cost per sample (constants reused): %.2fx\n", isReuse / uniReuse);
  std::printf("(checksum %.6g)\n", checksum);
  return 0;
}
