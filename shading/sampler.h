// The sampler interface: where the uniform numbers that drive Monte Carlo estimates come from.
// BSDFs and lights never see a sampler; they take the numbers as arguments, so that the same
// code serves independent, stratified and low-discrepancy samplers.
#pragma once

#include <cstdint>

#include "shading/rng.h"
#include "shading/vecmath.h"

namespace shading {

class Sampler {
 public:
  virtual ~Sampler() = default;
  // Positions the sampler at sample `sampleIndex` of the integration domain `domainIndex`
  // (a pixel, a shading point). Values depend only on (seed, domain, sample), never on the order
  // in which domains are visited, which keeps renders independent of the thread count.
  virtual void startSample(uint64_t domainIndex, uint32_t sampleIndex) = 0;
  virtual float get1D() = 0;
  virtual Vec2 get2D() = 0;
};

// Independent uniform random numbers: the baseline every other sampler is compared against.
class IndependentSampler final : public Sampler {
 public:
  explicit IndependentSampler(uint64_t seed) : seed_(seed) {}

  void startSample(uint64_t domainIndex, uint32_t sampleIndex) override {
    rng_.seed(mixBits(domainIndex ^ mixBits(seed_)), sampleIndex);
  }
  float get1D() override { return rng_.nextFloat(); }
  Vec2 get2D() override {
    const float u = rng_.nextFloat();
    return {u, rng_.nextFloat()};
  }

 private:
  uint64_t seed_;
  Pcg32 rng_;
};

}  // namespace shading
