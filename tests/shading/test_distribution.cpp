// shading/distribution.h: piecewise-constant 1D and 2D distributions.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "shading/distribution.h"
#include "shading/rng.h"
#include "tests/hair/chi_square.h"

using shading::Distribution1D;
using shading::Distribution2D;
using shading::Vec2;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kBelowOne = 0x1.fffffep-1f;

// Every value of u a sampler can produce near the ends, plus a regular sweep.
std::vector<float> edgeAndSweepUs() {
  std::vector<float> us{0.0f, 0x1p-24f, 0.5f, kBelowOne, 1.0f, -0.25f, 7.0f, kNaN, kInf, -kInf};
  for (int i = 0; i < 4096; ++i)
    us.push_back(static_cast<float>(i) / 4096);
  return us;
}

}  // namespace

TEST_CASE("Distribution1D: integral, probabilities and densities", "[shading][distribution]") {
  const std::vector<float> f{1, 3, 0, 4};
  const Distribution1D d(f);
  REQUIRE(d.size() == 4);
  CHECK(d.integral() == Approx(2));
  CHECK(d.discreteProbability(0) == Approx(1.0 / 8));
  CHECK(d.discreteProbability(1) == Approx(3.0 / 8));
  CHECK(d.discreteProbability(2) == 0);
  CHECK(d.discreteProbability(3) == Approx(4.0 / 8));
  CHECK(d.discreteProbability(4) == 0);  // out of range
  CHECK(d.density(0.1f) == Approx(0.5));
  CHECK(d.density(0.3f) == Approx(1.5));
  CHECK(d.density(0.6f) == 0);
  CHECK(d.density(1.0f) == Approx(2));  // x = 1 belongs to the last cell
  CHECK(d.density(-0.1f) == 0);
  CHECK(d.density(1.5f) == 0);
  CHECK(d.density(kNaN) == 0);
}

TEST_CASE("Distribution1D: samples lie in 0 <= u < 1, in the cell they report, never a zero cell",
          "[shading][distribution]") {
  const std::vector<float> f{1, 3, 0, 4, 0, 0, 2};
  const Distribution1D d(f);
  for (float u : edgeAndSweepUs()) {
    INFO("u = " << u);
    float pdf = -1;
    size_t cell = 99;
    const float x = d.sampleContinuous(u, &pdf, &cell);
    REQUIRE(x >= 0);
    REQUIRE(x < 1);
    CHECK(cell < f.size());
    CHECK(f[cell] > 0);
    CHECK(d.cellOf(x) == cell);
    CHECK(pdf == d.density(x));
    float probability = -1, remapped = -1;
    const size_t k = d.sampleDiscrete(u, &probability, &remapped);
    CHECK(k == cell);
    CHECK(f[k] > 0);
    CHECK(probability == d.discreteProbability(k));
    CHECK(remapped >= 0);
    CHECK(remapped < 1);
  }
}

TEST_CASE("Distribution1D: the remapped number is uniform within the chosen cell",
          "[shading][distribution]") {
  // Cell 1 takes u in [0.25, 1); its remapped numbers are (u - 0.25) / 0.75.
  const std::vector<float> f{1, 3};
  const Distribution1D d(f);
  float remapped;
  CHECK(d.sampleDiscrete(0.625f, nullptr, &remapped) == 1);
  CHECK(remapped == Approx(0.5));
  CHECK(d.sampleDiscrete(0.125f, nullptr, &remapped) == 0);
  CHECK(remapped == Approx(0.5));
}

TEST_CASE("Distribution1D: zeros, negatives, NaN and infinities", "[shading][distribution]") {
  SECTION("nothing positive samples uniformly") {
    const std::vector<float> f{kNaN, -1, kInf, 0};
    const Distribution1D d(f);
    CHECK(d.integral() == 0);
    for (size_t i = 0; i < 4; ++i)
      CHECK(d.discreteProbability(i) == Approx(0.25));
    float pdf;
    CHECK(d.sampleContinuous(0.3f, &pdf) == Approx(0.3));
    CHECK(pdf == 1);
    CHECK(d.density(0.9f) == 1);
  }
  SECTION("bad values among good ones count as 0") {
    const std::vector<float> f{kNaN, 2, -kInf, kInf};
    const Distribution1D d(f);
    for (float u : edgeAndSweepUs())
      CHECK(d.sampleDiscrete(u) == 1);
    CHECK(d.discreteProbability(1) == 1);
    CHECK(d.density(0.3f) == Approx(4));
  }
  SECTION("huge values neither overflow nor lose the small ones") {
    const std::vector<float> f{3e38f, 3e38f, 3e38f, 1e30f};
    const Distribution1D d(f);
    CHECK(std::isfinite(d.integral()));
    CHECK(d.discreteProbability(0) == Approx(1.0 / 3).epsilon(1e-6));
    CHECK(d.discreteProbability(3) > 0);
  }
  SECTION("no cells: nothing is sampled") {
    const Distribution1D d;
    float pdf = -1, probability = -1;
    CHECK(d.sampleContinuous(0.5f, &pdf) == 0);
    CHECK(pdf == 0);
    CHECK(d.sampleDiscrete(0.5f, &probability) == 0);
    CHECK(probability == 0);
    CHECK(d.density(0.5f) == 0);
    CHECK(d.discreteProbability(0) == 0);
  }
}

TEST_CASE("Distribution1D: sample histogram matches the function", "[shading][distribution]") {
  // 64 cells of a bumpy function with zeros, 1e6 samples: chi-square at significance 0.01
  // (63 degrees of freedom). Samples in a zero cell fail outright.
  std::vector<float> f(64);
  for (size_t i = 0; i < f.size(); ++i)
    f[i] = i % 7 == 3 ? 0.0f : 1.0f + std::sin(0.3f * static_cast<float>(i)) * 0.9f;
  const Distribution1D d(f);
  constexpr int kN = 1000000;
  std::vector<double> observed(f.size(), 0), expected(f.size());
  shading::Pcg32 rng(11, 12);
  for (int i = 0; i < kN; ++i) {
    float pdf;
    const float x = d.sampleContinuous(rng.nextFloat(), &pdf);
    observed[d.cellOf(x)] += 1;
  }
  for (size_t i = 0; i < f.size(); ++i)
    expected[i] = kN * d.discreteProbability(i);
  const hairtest::ChiSquareResult chi = hairtest::chiSquareTest(observed, expected);
  INFO(chi.summary());
  CHECK(chi.zeroCellSamples == 0);
  CHECK(chi.pValue > 0.01);
}

TEST_CASE("Distribution1D: a million cells keep their shares", "[shading][distribution]") {
  // Float cdf entries near 1 are 6e-8 apart, about a tenth of a cell here: sampling must still
  // find the right cell and report its density for any u.
  std::vector<float> f(1 << 20, 1.0f);
  f[123456] = 1000;
  const Distribution1D d(f);
  const double total = (1 << 20) - 1 + 1000.0;
  CHECK(d.discreteProbability(123456) == Approx(1000 / total).epsilon(1e-5));
  shading::Pcg32 rng(3, 4);
  for (int i = 0; i < 10000; ++i) {
    float pdf;
    size_t cell;
    const float x = d.sampleContinuous(rng.nextFloat(), &pdf, &cell);
    REQUIRE(d.cellOf(x) == cell);
    REQUIRE(pdf == d.density(x));
  }
}

TEST_CASE("Distribution2D: density integrates to 1 and matches sample()",
          "[shading][distribution]") {
  constexpr int kW = 8, kH = 5;
  std::vector<float> f(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      f[y * kW + x] = y == 2 ? 0.0f : 1.0f + static_cast<float>((x * 7 + y * 3) % 5);
  const Distribution2D d(f, kW, kH);
  double integral = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      integral += d.density({(x + 0.5f) / kW, (y + 0.5f) / kH}) / (kW * kH);
  CHECK(integral == Approx(1).epsilon(1e-6));

  // 1e6 samples into the 40 cells (32 non-zero): chi-square at significance 0.01.
  constexpr int kN = 1000000;
  std::vector<double> observed(f.size(), 0), expected(f.size());
  shading::Pcg32 rng(21, 22);
  for (int i = 0; i < kN; ++i) {
    float pdf;
    const Vec2 p = d.sample({rng.nextFloat(), rng.nextFloat()}, &pdf);
    REQUIRE(p.x >= 0);
    REQUIRE(p.x < 1);
    REQUIRE(p.y >= 0);
    REQUIRE(p.y < 1);
    REQUIRE(pdf == d.density(p));
    const int cx = std::min(static_cast<int>(p.x * kW), kW - 1);
    const int cy = std::min(static_cast<int>(p.y * kH), kH - 1);
    observed[cy * kW + cx] += 1;
  }
  for (int c = 0; c < kW * kH; ++c)
    expected[c] = kN * d.density({(c % kW + 0.5f) / kW, (c / kW + 0.5f) / kH}) / (kW * kH);
  const hairtest::ChiSquareResult chi = hairtest::chiSquareTest(observed, expected);
  INFO(chi.summary());
  CHECK(chi.zeroCellSamples == 0);
  CHECK(chi.pValue > 0.01);
}

TEST_CASE("Distribution2D: degenerate input", "[shading][distribution]") {
  SECTION("a size that does not match the values samples nothing") {
    const std::vector<float> f(10, 1.0f);
    const Distribution2D d(f, 4, 3);
    float pdf = -1;
    d.sample({0.5f, 0.5f}, &pdf);
    CHECK(pdf == 0);
    CHECK(d.density({0.5f, 0.5f}) == 0);
  }
  SECTION("an all-zero grid is uniform") {
    const std::vector<float> f(12, 0.0f);
    const Distribution2D d(f, 4, 3);
    for (float u : edgeAndSweepUs()) {
      float pdf;
      const Vec2 p = d.sample({u, 1 - u}, &pdf);
      CHECK(pdf == 1);
      CHECK(p.x >= 0);
      CHECK(p.x < 1);
      CHECK(p.y >= 0);
      CHECK(p.y < 1);
    }
  }
}
