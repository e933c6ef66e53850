// PCG32 (O'Neill 2014): a small, fast, statistically good generator with independent streams.
#pragma once

#include <cstdint>

namespace shading {

class Pcg32 {
 public:
  Pcg32() { seed(0, 0); }
  Pcg32(uint64_t sequenceIndex, uint64_t seedValue) { seed(sequenceIndex, seedValue); }

  void seed(uint64_t sequenceIndex, uint64_t seedValue) {
    state_ = 0;
    inc_ = (sequenceIndex << 1u) | 1u;
    nextUint();
    state_ += seedValue;
    nextUint();
  }

  uint32_t nextUint() {
    const uint64_t old = state_;
    state_ = old * 0x5851f42d4c957f2dULL + inc_;
    const auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }

  // Uniform in [0, 1): 24 random bits, so the result is never rounded up to 1.
  float nextFloat() { return static_cast<float>(nextUint() >> 8) * 0x1p-24f; }

 private:
  uint64_t state_ = 0, inc_ = 1;
};

// 64-bit finaliser (MurmurHash3's fmix64): decorrelates seeds, strand ids and pixel indices.
constexpr uint64_t mixBits(uint64_t v) {
  v ^= v >> 33;
  v *= 0xff51afd7ed558ccdULL;
  v ^= v >> 33;
  v *= 0xc4ceb9fe1a85ec53ULL;
  v ^= v >> 33;
  return v;
}

// A uniform float in [0, 1) determined by a 64-bit key. The offset keeps key 0 (which fmix64
// maps to 0) from always giving 0.
constexpr float hashToUnitFloat(uint64_t key) {
  return static_cast<float>(static_cast<uint32_t>(mixBits(key + 0x9e3779b97f4a7c15ULL) >> 40)) *
         0x1p-24f;
}

}  // namespace shading
