// Chi-square goodness of fit of HairBsdf::sample() against HairBsdf::pdf() (Mitsuba 3's method):
// samples binned in a (theta_i, phi) histogram in the fibre frame, expected counts from the pdf
// integrated over every cell with a Gauss-Legendre rule, cells expecting < 5 pooled, a sample in a
// cell expecting 0 fails, significance 0.01 with a Šidák correction over the family of
// configurations of each test case.
#include <catch2/catch.hpp>
#include <iostream>

#include "chi_square.h"
#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

constexpr double kFamilySignificance = 0.01;

struct Resolution {
  int nTheta, nPhi;
  long samples;
  int cellOrder;  // Gauss-Legendre points per cell and dimension for the expected counts
};
// Fast tier: 5-degree cells. Slow tier: 2-degree cells (the narrow lobes of beta 2, gamma 5 are
// then resolved) and 13x the samples.
constexpr Resolution kFast{36, 72, 200000, 4};
constexpr Resolution kSlow{90, 180, 4000000, 5};

struct Histograms {
  std::vector<double> mixture;
  std::array<std::vector<double>, hair::kHairLobeCount> lobe;  // samples by their lobe label
  long badSamples = 0;  // non-finite or non-unit directions, or pdf <= 0
};

// Draws `samples` directions from `sampler` at point `p` (deterministic seed).
Histograms drawSamples(const HairBsdf& sampler, const HairPoint& p, const AngleGrid& grid,
                       long samples, uint64_t seed) {
  Histograms h;
  h.mixture.assign(grid.cells(), 0);
  for (auto& l : h.lobe)
    l.assign(grid.cells(), 0);
  shading::Pcg32 rng(seed, 0x5eed);
  for (long n = 0; n < samples; ++n) {
    const float uLobe = rng.nextFloat();
    const Vec2 u{rng.nextFloat(), rng.nextFloat()};
    const hair::HairBsdfSample s = sampler.sample(p, uLobe, u);
    const int cell = grid.cellOf(s.wi);
    if (cell < 0 || std::abs(shading::length(s.wi) - 1) > 1e-5f || !(s.pdf > 0)) {
      ++h.badSamples;
      continue;
    }
    h.mixture[cell] += 1;
    const int lobe = int(s.lobe);
    if (lobe < hair::kHairLobeCount) h.lobe[lobe][cell] += 1;
  }
  return h;
}

struct Outcome {
  std::string where;
  ChiSquareResult result;
};

// The chi-square tests of one configuration: the mixture, and with importance sampling also each
// lobe's samples against that lobe's own density (lobes(...).pdf), for every lobe drawn at least
// 2000 times. The per-lobe tests check that sample() and pdf() use the same (alpha, beta) and
// ranges for each lobe, which the mixture alone could hide.
void testConfiguration(const HairBsdf& bsdf, const HairPoint& p, const Resolution& res,
                       uint64_t seed, const std::string& where, std::vector<Outcome>& out,
                       long& badSamples) {
  const AngleGrid grid{res.nTheta, res.nPhi, p.phiO};
  const Histograms h = drawSamples(bsdf, p, grid, res.samples, seed);
  badSamples += h.badSamples;
  constexpr size_t K = hair::kHairLobeCount + 1;  // the mixture, then every lobe
  const auto integrals = cellIntegrals<K>(grid, res.cellOrder, [&](Vec3 wi) {
    std::array<double, K> d{};
    d[0] = bsdf.pdf(p, wi);
    const hair::HairLobeValues v = bsdf.lobes(p, wi);
    for (int x = 0; x < hair::kHairLobeCount; ++x)
      d[x + 1] = v.pdf[x];
    return d;
  });
  const auto expected = [&](size_t j, double count) {
    std::vector<double> e(integrals.size());
    for (size_t c = 0; c < e.size(); ++c)
      e[c] = count * integrals[c][j];
    return e;
  };
  out.push_back({where + " mixture", chiSquareTest(h.mixture, expected(0, double(res.samples)))});
  if (bsdf.sampling() != shading::BsdfSampling::Importance) return;
  static const char* names[] = {"R", "TT", "TRT", "G", "D"};
  for (int x = 0; x < hair::kHairLobeCount; ++x) {
    double count = 0;
    for (double c : h.lobe[x])
      count += c;
    if (count < 2000) continue;
    const ChiSquareResult r = chiSquareTest(h.lobe[x], expected(x + 1, count));
    // A broad lobe drawn a few thousand times (the diffuse lobe at grazing views) expects fewer
    // than 5 samples in every cell: pooled into one cell, its test has no degree of freedom.
    if (r.dof == 0 && r.cellsPooled == int(h.lobe[x].size())) continue;
    out.push_back({where + " lobe " + names[x], r});
  }
}

void checkOutcomes(const std::vector<Outcome>& outcomes, long badSamples) {
  const double level = sidakSignificance(kFamilySignificance, int(outcomes.size()));
  Tally t;
  double smallest = 1;
  std::string smallestWhere;
  for (const Outcome& o : outcomes) {
    if (o.result.pValue < smallest) smallest = o.result.pValue, smallestWhere = o.where;
    t.check(o.result.pValue > level && o.result.zeroCellSamples == 0 && o.result.dof > 0,
            [&] { return str(o.where, ": ", o.result.summary()); });
  }
  std::cout << outcomes.size() << " chi-square tests, per-test level " << level
            << ", smallest p = " << smallest << " (" << smallestWhere << ")\n";
  CHECK(badSamples == 0);
  CHECK_TALLY(t);
}

void runFamily(shading::BsdfSampling sampling, const Resolution& res) {
  std::vector<Outcome> outcomes;
  long badSamples = 0;
  uint64_t seed = sampling == shading::BsdfSampling::Importance ? 1000 : 2000;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params, sampling);
    for (double thetaODeg : kViewThetas) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, uint32_t(seed));
      testConfiguration(bsdf, p, res, ++seed, str(mc.name, " theta_o=", thetaODeg), outcomes,
                        badSamples);
    }
  }
  checkOutcomes(outcomes, badSamples);
}

}  // namespace

TEST_CASE("chi-square statistics helpers", "[hair][statistics]") {
  // Q(1/2, x) = erfc(sqrt(x)) and Q(n, x) = exp(-x) sum_{k<n} x^k/k!: closed forms that do not
  // share code with the series / continued fraction.
  for (double x : {0.01, 0.3, 1.0, 2.5, 7.0, 30.0})
    CHECK(regularizedGammaQ(0.5, x) == Approx(std::erfc(std::sqrt(x))).epsilon(1e-12));
  for (int n : {1, 2, 5, 20, 60, 400})
    for (double x : {0.5 * n, 1.0 * n, 1.3 * n + 2}) {
      double logTerm = -x, sum = 0;  // log of exp(-x) x^k / k!
      for (int k = 0; k < n; ++k) {
        sum += std::exp(logTerm);
        logTerm += std::log(x) - std::log(k + 1.0);
      }
      INFO("n=" << n << " x=" << x);
      CHECK(regularizedGammaQ(n, x) == Approx(sum).epsilon(1e-9).margin(1e-300));
    }
  CHECK(chiSquareSurvival(3.841458820694124, 1) == Approx(0.05).epsilon(1e-9));
  CHECK(chiSquareSurvival(0, 7) == 1);
  CHECK(sidakSignificance(0.01, 1) == Approx(0.01));
  CHECK(1 - std::pow(1 - sidakSignificance(0.01, 60), 60) == Approx(0.01).epsilon(1e-9));

  // Pooling: cells expecting < 5 are pooled, then larger ones until the pool expects >= 5.
  const ChiSquareResult r = chiSquareTest({1, 0, 4, 3, 12, 18, 0}, {0.5, 1, 2, 3, 10, 20, 0});
  // pool: expected 0.5 + 1 + 2 + 3 = 6.5, observed 8; cells 10 and 20 on their own.
  const double stat = (8 - 6.5) * (8 - 6.5) / 6.5 + 4.0 / 10 + 4.0 / 20;
  CHECK(r.statistic == Approx(stat));
  CHECK(r.dof == 2);
  CHECK(r.cellsPooled == 4);
  CHECK(r.zeroCellSamples == 0);
  CHECK(chiSquareTest({1, 2}, {0, 3}).zeroCellSamples == 1);
}

TEST_CASE("importance sampling passes chi-square against pdf", "[hair][chi2]") {
  runFamily(shading::BsdfSampling::Importance, kFast);
}

TEST_CASE("uniform sampling passes chi-square against pdf", "[hair][chi2]") {
  // The uniform sampler does not depend on the material: fewer samples suffice.
  runFamily(shading::BsdfSampling::Uniform, {kFast.nTheta, kFast.nPhi, 100000, 3});
}

TEST_CASE("importance sampling passes chi-square on a fine histogram", "[hair][chi2][slow]") {
  runFamily(shading::BsdfSampling::Importance, kSlow);
}

TEST_CASE("uniform sampling passes chi-square on a fine histogram", "[hair][chi2][slow]") {
  runFamily(shading::BsdfSampling::Uniform, {90, 180, 1000000, 4});
}

TEST_CASE("chi-square detects samplers that do not match the pdf", "[hair][chi2]") {
  // Each sampler below is slightly wrong; the test must reject it at the fast resolution,
  // otherwise passing proves nothing.
  const HairBsdf bsdf;
  const HairPoint p = bsdf.prepare(viewDirection(30), kHairCs, 5);
  const AngleGrid grid{kFast.nTheta, kFast.nPhi, p.phiO};
  const std::vector<double> expected =
      expectedCounts(grid, double(kFast.samples), kFast.cellOrder,
                     [&](Vec3 wi) { return double(bsdf.pdf(p, wi)); });
  const auto pValueOf = [&](const HairPoint& sampled) {
    const double pv =
        chiSquareTest(drawSamples(bsdf, sampled, grid, kFast.samples, 77).mixture, expected).pValue;
    std::cout << "chi-square power check: p = " << pv << "\n";
    return pv;
  };
  CHECK(pValueOf(p) > 1e-3);  // the unmodified sampler passes with this seed

  HairPoint trtUsesR = p;  // hair-model.md's pitfall: TRT samples with R's (A, B)
  trtUsesR.longitudinal[2] = trtUsesR.longitudinal[0];
  CHECK(pValueOf(trtUsesR) < 1e-6);

  HairPoint glintShifted = p;  // glint sampled 5 degrees (a third of gamma_G) off
  glintShifted.phiG += float(ref::radians(5));
  CHECK(pValueOf(glintShifted) < 1e-6);

  HairPoint lobeChoice = p;  // 3% of the samples moved from R to TT
  lobeChoice.lobeCdf[0] -= 0.03f;
  CHECK(pValueOf(lobeChoice) < 1e-6);

  HairPoint stale = p;  // longitudinal ranges left over from a point 10 degrees away
  stale.longitudinal = bsdf.prepare(viewDirection(20), kHairCs, 5).longitudinal;
  CHECK(pValueOf(stale) < 1e-6);

  HairPoint rUsesTrt = p;  // R sampled with TRT's (A, B)
  rUsesTrt.longitudinal[0] = p.longitudinal[2];
  CHECK(pValueOf(rUsesTrt) < 1e-6);
}
