// HairBsdf against the independent double-precision reference of hair_reference.h.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <numeric>

#include "hair_reference.h"
#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

// The lobe-choice probabilities: float interpolation of a table that the library and the reference
// integrate by different rules. Within 2 degrees of the fibre axis the table's end view has a
// feature 1e-4 rad wide (cos(theta_i) / cos(theta_d) near theta_i = -theta_o), where the two
// agree to 2e-5; elsewhere to 2e-6.
constexpr double kRelProbability = 1e-4;

double degreesOf(float radians) {
  return double(radians) * 180 / ref::kPi;
}

// The material the reference sees at this point: parameters from the HairParameters, the glint
// position read from the point (the per-strand hash is tested in test_batch and test_glint).
ref::Material referenceAt(const HairParameters& params, Color cs, const HairPoint& p) {
  return ref::resolve(params, cs, degreesOf(p.phiG));
}

// How many values passed only thanks to the angle-error allowance of referenceTolerance (i.e.
// missed the plain 1e-4 relative tolerance; all within 3 degrees of phi = +-pi), and the worst
// plain relative error among the rest (values above 1e-20).
struct ConditioningStats {
  long values = 0, allowanceOnly = 0;
  double worstRelative = 0;
};
ConditioningStats gStats;

// Compares eval, pdf, lobes and the lobe-choice probabilities at (wo, wi).
void compareAt(const HairBsdf& bsdf, const MaterialCase& mc, Vec3 wo, Vec3 wi, uint32_t strand,
               Tally& t) {
  const HairPoint p = bsdf.prepare(wo, mc.cs, strand);
  const ref::Material m = referenceAt(mc.params, mc.cs, p);
  const ref::Angles a = ref::anglesOf(wo, wi);
  const std::vector<double> want = referenceValues(m, a);
  const std::vector<double> tol = referenceTolerance(m, a, want);

  const shading::BsdfValue v = bsdf.eval(p, wi);
  const float pdfOnly = bsdf.pdf(p, wi);
  const hair::HairLobeValues lv = bsdf.lobes(p, wi);
  std::vector<double> got{v.f.r, v.f.g, v.f.b, v.pdf};
  for (int x = 0; x < ref::kLobeCount; ++x)
    for (double y : {lv.f[x].r, lv.f[x].g, lv.f[x].b, lv.pdf[x]})
      got.push_back(y);

  const auto where = [&] {
    return str(mc.name, " theta_o=", a.thetaO * 180 / ref::kPi,
               " theta_i=", a.thetaI * 180 / ref::kPi, " phi=", a.phi * 180 / ref::kPi, " deg: ");
  };
  const auto label = [](size_t i) {
    static const char* lobes[] = {"R", "TT", "TRT", "G", "D"};
    static const char* parts[] = {"f.r", "f.g", "f.b", "pdf"};
    return i < 4 ? str("eval ", parts[i]) : str("lobe ", lobes[i / 4 - 1], " ", parts[i % 4]);
  };
  for (size_t i = 0; i < want.size(); ++i) {
    const double err = std::abs(got[i] - want[i]);
    ++gStats.values;
    if (err > kRefRel * std::abs(want[i]) + kRefFloor) {
      ++gStats.allowanceOnly;
      // cos(phi/2) vanishes linearly at phi = +-pi: the only place where the allowance should
      // be needed for these directions.
      t.check(std::abs(a.phi) > ref::radians(177), [&] {
        return str(where(), label(i), " = ", got[i], ", reference ", want[i],
                   ": needs the angle-error allowance away from phi = +-pi");
      });
    } else if (want[i] > 1e-20) {
      gStats.worstRelative = std::max(gStats.worstRelative, err / want[i]);
    }
    t.check(std::isfinite(got[i]) && err <= tol[i], [&] {
      return str(where(), label(i), " = ", got[i], ", reference ", want[i], " (tolerance ", tol[i],
                 ")");
    });
  }
  t.check(std::isfinite(pdfOnly) && std::abs(pdfOnly - want[3]) <= tol[3],
          [&] { return str(where(), "pdf() = ", pdfOnly, ", reference ", want[3]); });

  const auto probRef = ref::lobeProbabilities(m, a.thetaO);
  for (int x = 0; x < ref::kLobeCount; ++x)
    t.check(closeTo(p.lobePdf[x], probRef[x], kRelProbability, 1e-7),
            [&] { return str(where(), "P_", x, " = ", p.lobePdf[x], ", reference ", probRef[x]); });
}

// The family plus materials that set every lobe parameter explicitly, with colours.
std::vector<MaterialCase> referenceMaterials() {
  std::vector<MaterialCase> cases = materialFamily();
  MaterialCase explicitLobes{"explicit lobes", {}, {0.3f, 0.5f, 0.9f}};
  HairParameters& e = explicitLobes.params;
  e.Cr = {0.9f, 0.8f, 0.7f};
  e.Ir = 0.7f;
  e.alphaR = -9;
  e.betaR = 6;
  e.Ctt = Color{0.8f, 0.4f, 0.1f};
  e.Itt = 1.5f;
  e.alphaTT = 3;
  e.betaTT = 4;
  e.gammaTT = 25;
  e.Ctrt = Color{0.6f, 0.3f, 0.3f};
  e.Itrt = 0.8f;
  e.alphaTRT = 12;
  e.betaTRT = 11;
  e.Ig = 3;
  e.gammaG = 20;
  e.phiG = 42;
  e.phiGjitter = 0;
  e.Kd = 0.2f;
  cases.push_back(explicitLobes);
  MaterialCase cauchyExplicit = explicitLobes;
  cauchyExplicit.name = "explicit lobes cauchy";
  cauchyExplicit.params.lobeShape = hair::LobeShape::Cauchy;
  cases.push_back(cauchyExplicit);
  MaterialCase positiveShift{"positive alphaR, TT only colour", {}, kHairCs};
  positiveShift.params.alphaR = 8;
  positiveShift.params.Ctt = Color{1, 0.2f, 0};
  positiveShift.params.phiG = 30;
  cases.push_back(positiveShift);
  return cases;
}

}  // namespace

// Each lobe's directional albedo lum(∫ f_X cos(theta_i) dω_i) at view theta_o by `rule`.
std::array<double, ref::kLobeCount> sphereAlbedos(const ref::Material& m, const SphereRule& rule,
                                                  double thetaO) {
  std::array<double, ref::kLobeCount> albedo{};
  for (size_t j = 0; j < rule.theta.x.size(); ++j) {
    const double thetaI = rule.theta.x[j];
    const double cosI = std::cos(thetaI);
    for (size_t k = 0; k < rule.phi.x.size(); ++k) {
      const auto f = ref::lobeValues(m, {thetaO, thetaI, rule.phi.x[k]});
      for (int x = 0; x < ref::kLobeCount; ++x)
        albedo[x] += rule.theta.w[j] * rule.phi.w[k] * cosI * cosI * ref::luminance(f[x]);
    }
  }
  return albedo;
}

// The lobe-choice table's view nearest to theta_o (degrees).
int nearestLobeChoiceView(double thetaODeg) {
  return int(std::lround((thetaODeg / 180 + 0.5) * (hair::kLobeChoiceViews - 1)));
}

TEST_CASE("reference densities integrate to one and lobe albedos are integrals of f cos",
          "[hair][reference]") {
  // Validates the reference itself, in double precision, before anything is compared with it.
  Tally t;
  for (const MaterialCase& mc : referenceMaterials()) {
    const ref::Material m = ref::resolve(mc.params, mc.cs);
    for (double viewDeg : kViewThetas) {
      // At the table's views the lobe-choice probabilities are the albedos themselves.
      const int view = nearestLobeChoiceView(viewDeg);
      const double thetaO = ref::lobeChoiceView(view);
      const double thetaODeg = thetaO * 180 / ref::kPi;
      // 4-degree panels of order 8 (refined around the lobes) integrate the narrowest Cauchy
      // here (scale 2 beta = 4 degrees in theta_i) to ~1e-10.
      const SphereRule rule = sphereRule(m, thetaO, ref::radians(4), 8);
      std::array<double, ref::kLobeCount> integral{};
      double mixture = 0;
      const auto prob = ref::lobeProbabilities(m, thetaO);
      for (size_t j = 0; j < rule.theta.x.size(); ++j) {
        const double thetaI = rule.theta.x[j];
        const double wt = rule.theta.w[j] * std::cos(thetaI);
        for (size_t k = 0; k < rule.phi.x.size(); ++k) {
          const ref::Angles a{thetaO, thetaI, rule.phi.x[k]};
          const auto p = ref::lobePdfs(m, a);
          for (int x = 0; x < ref::kLobeCount; ++x) {
            integral[x] += wt * rule.phi.w[k] * p[x];
            mixture += wt * rule.phi.w[k] * prob[x] * p[x];
          }
        }
      }
      // mixturePdf is the same sum; spot-check it once per view.
      const ref::Angles spot{thetaO, 0.3, 1.1};
      double sum = 0;
      for (int x = 0; x < ref::kLobeCount; ++x)
        sum += prob[x] * ref::lobePdfs(m, spot)[x];
      t.check(closeTo(ref::mixturePdf(m, spot), sum, 1e-14), [&] { return str("mixturePdf"); });
      for (int x = 0; x < ref::kLobeCount; ++x)
        t.check(std::abs(integral[x] - 1) < 1e-9, [&] {
          return str(mc.name, " theta_o=", thetaODeg, " lobe ", x, " integral ", integral[x]);
        });
      t.check(std::abs(mixture - 1) < 1e-9,
              [&] { return str(mc.name, " theta_o=", thetaODeg, " mixture integral ", mixture); });

      // Lobe albedos: the sphere integral of f cos, from the reference's own f, in (theta_i, phi)
      // where lobeAlbedosAtView integrates in theta_i only.
      const auto albedo = sphereAlbedos(m, rule, thetaO);
      const auto want = ref::lobeAlbedosAtView(m, view);
      for (int x = 0; x < ref::kLobeCount; ++x)
        t.check(closeTo(want[x], albedo[x], 1e-9, 1e-300), [&] {
          return str(mc.name, " theta_o=", thetaODeg, " albedo ", x, " = ", want[x],
                     ", sphere integral ", albedo[x]);
        });

      // Between two views the probabilities are interpolated; halfway, where that departs most
      // from the albedo shares at the view itself, it stays within 0.5% absolute (measured: 0.11%
      // at theta_o = 87 degrees, below 0.05% at the other views).
      if (view + 1 < hair::kLobeChoiceViews) {
        const double mid = 0.5 * (thetaO + ref::lobeChoiceView(view + 1));
        const auto shares = sphereAlbedos(m, sphereRule(m, mid, ref::radians(4), 8), mid);
        const double total = std::accumulate(shares.begin(), shares.end(), 0.0);
        const auto interpolated = ref::lobeProbabilities(m, mid);
        for (int x = 0; x < ref::kLobeCount; ++x)
          t.check(std::abs(interpolated[x] - shares[x] / total) < 0.005, [&] {
            return str(mc.name, " theta_o=", mid * 180 / ref::kPi, " P_", x, " = ", interpolated[x],
                       ", albedo share ", shares[x] / total);
          });
      }
    }
  }
  CHECK_TALLY(t);
}

TEST_CASE("eval pdf and lobes match the double reference", "[hair][reference]") {
  shading::Pcg32 rng(2024, 1);
  const auto uniformIn = [&](double lo, double hi) { return lo + (hi - lo) * rng.nextFloat(); };
  for (const MaterialCase& mc : referenceMaterials()) {
    Tally t;
    const HairBsdf bsdf(mc.params);
    // Random pairs of directions with |theta| < 89 degrees (the library clamps only within
    // 1e-4 rad of the poles, and cos^2 theta_d >= cos^2 89 > 1e-4 there).
    for (int n = 0; n < 3000; ++n) {
      const double lim = ref::radians(89);
      const Vec3 wo = hair::fibreDirection(float(uniformIn(-lim, lim)), float(uniformIn(-4, 4)));
      const Vec3 wi = hair::fibreDirection(float(uniformIn(-lim, lim)), float(uniformIn(-4, 4)));
      compareAt(bsdf, mc, wo, wi, rng.nextUint(), t);
    }
    // Structured directions: lobe peaks, the mirror direction, back and forward scattering, the
    // glint positions.
    const ref::Material m = ref::resolve(mc.params, mc.cs);
    for (double thetaODeg : {-85.0, -60.0, -20.0, 0.0, 10.0, 45.0, 80.0}) {
      const double thetaO = ref::radians(thetaODeg);
      std::vector<double> thetas{-thetaO, 0.0, ref::radians(88.5), ref::radians(-88.5)};
      for (int x = 0; x < 3; ++x)
        for (double k : {0.0, 1.0, -1.0, 3.0})
          thetas.push_back(2 * m.alpha[x] - thetaO + k * 2 * m.beta[x]);
      const std::vector<double> phis{0.0,    ref::kPi, -ref::kPi + 1e-6,  ref::kPi / 2,
                                     m.phiG, -m.phiG,  m.phiG + m.gammaG, ref::kPi - m.gammaTT};
      for (double thetaI : thetas) {
        if (std::abs(thetaI) > ref::radians(89)) continue;
        for (double phi : phis) {
          const Vec3 wo = hair::fibreDirection(float(thetaO), float(kViewPhi));
          compareAt(bsdf, mc, wo, directionAt(thetaI, kViewPhi, phi), 7, t);
        }
      }
    }
    INFO(mc.name);
    CHECK_TALLY(t);
  }
  std::cout << "reference comparison: " << gStats.values << " values, " << gStats.allowanceOnly
            << " outside plain 1e-4 relative (ill-conditioned, within the angle-error allowance);"
            << " worst relative error of the others " << gStats.worstRelative << "\n";
}

TEST_CASE("uniform sampling strategy has the same f and pdf 1 over 4 pi", "[hair][reference]") {
  shading::Pcg32 rng(5, 5);
  Tally t;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf importance(mc.params), uniform(mc.params, shading::BsdfSampling::Uniform);
    for (int n = 0; n < 500; ++n) {
      const Vec3 wo = hair::fibreDirection(2.8f * rng.nextFloat() - 1.4f, 6 * rng.nextFloat());
      const Vec3 wi = hair::fibreDirection(2.8f * rng.nextFloat() - 1.4f, 6 * rng.nextFloat());
      const HairPoint pi = importance.prepare(wo, mc.cs, 3), pu = uniform.prepare(wo, mc.cs, 3);
      const shading::BsdfValue vi = importance.eval(pi, wi), vu = uniform.eval(pu, wi);
      t.check(vi.f == vu.f, [&] { return str(mc.name, ": uniform f differs from importance f"); });
      t.check(vu.pdf == shading::kUniformSpherePdf && uniform.pdf(pu, wi) == vu.pdf,
              [&] { return str(mc.name, ": uniform pdf = ", vu.pdf); });
    }
  }
  CHECK(std::abs(double(shading::kUniformSpherePdf) * 4 * ref::kPi - 1) < 1e-7);
  CHECK_TALLY(t);
}
