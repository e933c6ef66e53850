// Stratified sample patterns per shading point: the first two dimensions of the Sobol'
// sequence (a (0,2)-sequence: every power-of-two prefix is stratified in every elementary
// interval), Owen-scrambled with Burley's hash-based nested uniform scrambling ("Practical
// Hash-based Owen Scrambling", JCGT 2020). Each pattern is identified by a 64-bit seed; the
// sample index is shuffled by the same scrambling, so patterns with different seeds used side by
// side (the lobe choice and the direction of one BSDF sample) are decorrelated.
#pragma once

#include <cstdint>

#include "shading/rng.h"
#include "shading/vecmath.h"

namespace shading {

inline uint32_t reverseBits(uint32_t x) {
  x = (x << 16) | (x >> 16);
  x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
  x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
  x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
  x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
  return x;
}

// A random permutation of the binary digits of x that is an Owen scramble: each bit is flipped
// depending only on the bits above it (Laine and Karras's hash, on reversed bits).
inline uint32_t owenScramble(uint32_t x, uint32_t seed) {
  x = reverseBits(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return reverseBits(x);
}

// The two generator matrices of the (0,2)-sequence: van der Corput, and Sobol's second.
inline uint32_t sobolDimension0(uint32_t index) {
  return reverseBits(index);
}
inline uint32_t sobolDimension1(uint32_t index) {
  uint32_t result = 0;
  for (uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1)
    if (index & 1u) result ^= v;
  return result;
}

// 32 random bits to a float in [0, 1) that never rounds up to 1.
inline float bitsToUnitFloat(uint32_t bits) {
  return static_cast<float>(bits >> 8) * 0x1p-24f;
}

// The scrambled 2D pattern `seed`, its scrambling keys derived once for all of its samples.
class StratifiedPattern2D {
 public:
  explicit StratifiedPattern2D(uint64_t seed) {
    const uint64_t h = mixBits(seed);
    indexKey_ = static_cast<uint32_t>(h);
    xKey_ = static_cast<uint32_t>(h >> 32);
    yKey_ = static_cast<uint32_t>(mixBits(h));
  }
  Vec2 operator()(uint32_t index) const {
    const uint32_t i = owenScramble(index, indexKey_);
    return {bitsToUnitFloat(owenScramble(sobolDimension0(i), xKey_)),
            bitsToUnitFloat(owenScramble(sobolDimension1(i), yKey_))};
  }

 private:
  uint32_t indexKey_, xKey_, yKey_;
};

// The scrambled 1D pattern `seed`, likewise.
class StratifiedPattern1D {
 public:
  explicit StratifiedPattern1D(uint64_t seed) {
    const uint64_t h = mixBits(seed ^ 0x5bd1e995u);
    indexKey_ = static_cast<uint32_t>(h);
    key_ = static_cast<uint32_t>(h >> 32);
  }
  float operator()(uint32_t index) const {
    return bitsToUnitFloat(owenScramble(sobolDimension0(owenScramble(index, indexKey_)), key_));
  }

 private:
  uint32_t indexKey_, key_;
};

// Sample `index` of the scrambled 2D pattern `seed`.
inline Vec2 stratified2D(uint32_t index, uint64_t seed) {
  return StratifiedPattern2D(seed)(index);
}

// Sample `index` of the scrambled 1D pattern `seed`.
inline float stratified1D(uint32_t index, uint64_t seed) {
  return StratifiedPattern1D(seed)(index);
}

}  // namespace shading
