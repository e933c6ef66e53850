// shading::Pcg32 and the hash helpers: reference output, determinism, streams, range, uniformity.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <vector>

#include "shading/rng.h"

using shading::Pcg32;

TEST_CASE("Pcg32 reproduces the reference pcg32 output", "[shading][rng]") {
  // pcg32-demo of the PCG reference implementation (pcg-c-basic), seeded with
  // pcg32_srandom_r(&rng, initstate = 42, initseq = 54).
  Pcg32 rng(54, 42);
  const uint32_t expected[] = {0xa15c02b7, 0x7b47f409, 0xba1d3330,
                               0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (uint32_t e : expected)
    CHECK(rng.nextUint() == e);
}

TEST_CASE("Pcg32 is deterministic and its streams differ", "[shading][rng]") {
  Pcg32 a(3, 7), b(3, 7), otherStream(4, 7), otherSeed(3, 8);
  int sameStream = 0, sameSeed = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t x = a.nextUint();
    CHECK(x == b.nextUint());
    sameStream += x == otherStream.nextUint();
    sameSeed += x == otherSeed.nextUint();
  }
  CHECK(sameStream < 3);
  CHECK(sameSeed < 3);
  Pcg32 c;
  c.seed(3, 7);
  Pcg32 d(3, 7);
  CHECK(c.nextUint() == d.nextUint());  // seed() restarts the sequence
}

TEST_CASE("Pcg32 floats are uniform on the unit interval", "[shading][rng]") {
  Pcg32 rng(11, 12);
  constexpr int kN = 1000000, kBins = 100;
  std::vector<double> counts(kBins, 0);
  double sum = 0, lo = 1, hi = 0;
  for (int i = 0; i < kN; ++i) {
    const float u = rng.nextFloat();
    REQUIRE(u >= 0.0f);
    REQUIRE(u < 1.0f);
    lo = std::min(lo, double(u));
    hi = std::max(hi, double(u));
    sum += u;
    counts[int(u * kBins)] += 1;
  }
  CHECK(std::abs(sum / kN - 0.5) < 5 * std::sqrt(1.0 / 12 / kN));
  CHECK(lo < 1e-5);
  CHECK(hi > 1 - 1e-5);
  double chi2 = 0;
  for (double c : counts)
    chi2 += (c - kN / kBins) * (c - kN / kBins) / (kN / kBins);
  // 99 degrees of freedom: mean 99, sd 14; 170 is p ~ 3e-5.
  CHECK(chi2 < 170);
  // The largest value nextFloat can return is 1 - 2^-24, never 1.
  CHECK(float(0xffffffu) * 0x1p-24f == 1.0f - 0x1p-24f);
}

TEST_CASE("mixBits and hashToUnitFloat", "[shading][rng]") {
  static_assert(shading::mixBits(0) == 0);  // fmix64 maps 0 to 0
  std::set<uint64_t> seen;
  std::set<float> floats;
  for (uint64_t k = 1; k <= 100000; ++k) {
    seen.insert(shading::mixBits(k));
    const float h = shading::hashToUnitFloat(k);
    REQUIRE(h >= 0.0f);
    REQUIRE(h < 1.0f);
    CHECK(h == shading::hashToUnitFloat(k));
    floats.insert(h);
  }
  CHECK(seen.size() == 100000);  // fmix64 is a bijection
  CHECK(floats.size() > 99000);  // 24-bit values: a few collisions among 1e5
  // Consecutive keys give decorrelated values: mean of h(k) h(k+1) ~ 1/4.
  double sum = 0;
  for (uint64_t k = 0; k < 100000; ++k)
    sum += shading::hashToUnitFloat(k) * shading::hashToUnitFloat(k + 1);
  CHECK(std::abs(sum / 100000 - 0.25) < 0.005);
}
