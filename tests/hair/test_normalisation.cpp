// Every lobe's own density and the mixture density integrate to 1 over the sphere.
//
// Quadrature in (theta, phi) with dω = cos(theta) dtheta dphi: the solid-angle density has a
// 1/cos(theta) factor, so p cos(theta) is smooth up to the poles and a composite Gauss-Legendre
// rule, refined around the lobes (sphereRule), converges fast. (An equal-area grid in
// (sin theta, phi) converges very slowly near the poles: a quadrature artefact, not a bug.)
#include <catch2/catch.hpp>
#include <iostream>

#include "hair_test_support.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

// hair-model.md asks for 1 within 1e-3 and notes that the ISHair densities integrate to exactly 1.
// The quadrature below is accurate to ~1e-9 (checked on the double reference in
// test_reference.cpp) and the float32 densities to ~1e-6, so a much tighter tolerance still has
// a wide margin; a normalisation bug (e.g. TRT reusing R's range, 0.88-1.06) is far outside it.
constexpr double kTolerance = 1e-4;

// hair_bsdf.cpp moves directions within kPoleDistance = 1e-4 rad of the fibre axis onto that
// limit, in sample() and pdf() alike. pdf() then uses 1/cos(theta_clamped) where the true density
// has 1/cos(theta), so the last 1e-4 rad before each pole holds only about half of its mass
// (sample() puts the missing half exactly on the limit). This matters only when a lobe's
// longitudinal density is large at a pole, i.e. for views within about a degree of the fibre
// axis. The allowance is that band's whole mass, kPoleDistance times the reference longitudinal
// density at the pole.
constexpr double kPoleDistance = 1e-4;
double poleAllowance(const ref::Material& m, int lobe, double thetaO) {
  if (lobe == ref::kD) return 0;  // density cos^2(theta)/pi^2 vanishes at the poles
  const int x = lobe == ref::kG ? ref::kTRT : lobe;
  return kPoleDistance * (ref::longitudinalPdf(m, x, thetaO, kPi / 2) +
                          ref::longitudinalPdf(m, x, thetaO, -kPi / 2));
}

struct Integrals {
  std::array<double, hair::kHairLobeCount> lobe{};
  double mixture = 0;
};

Integrals integratePdfs(const HairBsdf& bsdf, const HairPoint& p, const SphereRule& rule) {
  Integrals out;
  for (size_t j = 0; j < rule.theta.x.size(); ++j) {
    const double theta = rule.theta.x[j];
    const double wt = rule.theta.w[j] * std::cos(theta);
    for (size_t k = 0; k < rule.phi.x.size(); ++k) {
      const Vec3 wi = directionAt(theta, p.phiO, rule.phi.x[k]);
      const double w = wt * rule.phi.w[k];
      const hair::HairLobeValues v = bsdf.lobes(p, wi);
      for (int x = 0; x < hair::kHairLobeCount; ++x)
        out.lobe[x] += w * v.pdf[x];
      out.mixture += w * bsdf.pdf(p, wi);
    }
  }
  return out;
}

void checkNormalisation(const std::vector<MaterialCase>& materials,
                        const std::vector<double>& views, double maxPanelDeg, int order) {
  double worst = 0;
  std::string worstWhere;
  Tally t;
  for (const MaterialCase& mc : materials) {
    const HairBsdf bsdf(mc.params);
    for (double thetaODeg : views) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, 11);
      const ref::Material m = ref::resolve(mc.params, mc.cs, double(p.phiG) * 180 / ref::kPi);
      const SphereRule rule = sphereRule(m, double(p.thetaO), ref::radians(maxPanelDeg), order);
      const Integrals in = integratePdfs(bsdf, p, rule);
      const auto record = [&](const char* what, double value, bool used, double allowance) {
        const std::string where = str(mc.name, " theta_o=", thetaODeg, " ", what);
        if (used && std::abs(value - 1) > worst) worst = std::abs(value - 1), worstWhere = where;
        t.check(std::abs(value - 1) <= kTolerance + allowance, [&] {
          return str(where, " integrates to ", value, " (pole allowance ", allowance, ")");
        });
      };
      static const char* names[] = {"R", "TT", "TRT", "G", "D"};
      double mixtureAllowance = 0;
      for (int x = 0; x < hair::kHairLobeCount; ++x) {
        const double allowance = poleAllowance(m, x, p.thetaO);
        mixtureAllowance += p.lobePdf[x] * allowance;
        record(names[x], in.lobe[x], p.lobePdf[x] > 0, allowance);
      }
      record("mixture", in.mixture, true, mixtureAllowance);
    }
  }
  std::cout << "pdf normalisation (" << maxPanelDeg << " deg panels, order " << order
            << "): worst |integral - 1| = " << worst << " (" << worstWhere << ")\n";
  CHECK_TALLY(t);
}

std::vector<double> familyViews() {
  return {kViewThetas.begin(), kViewThetas.end()};
}

}  // namespace

TEST_CASE("lobe and mixture pdfs integrate to one", "[hair][pdf]") {
  checkNormalisation(materialFamily(), familyViews(), 4.0, 6);
}

TEST_CASE("lobe and mixture pdfs integrate to one on a fine rule and many views",
          "[hair][pdf][slow]") {
  // Views up to 0.1 degree from the fibre axis (the pole clamp's allowance applies there).
  const std::vector<double> views{-89.9, -89, -85, -65, -40, -15, 0, 15, 40, 65, 85, 89, 89.9};
  std::vector<MaterialCase> materials = materialFamily();
  MaterialCase extreme{"extreme widths", {}};
  extreme.params.betaR = 0.5f;  // betaTT 0.25 is raised to 0.5 by the sanitizer
  extreme.params.gammaTT = 0.5f;
  extreme.params.gammaG = 0.5f;
  extreme.params.Kd = 0.1f;
  materials.push_back(extreme);
  MaterialCase wide{"widest", {}};
  wide.params.betaR = 45;
  wide.params.gammaTT = 90;
  wide.params.gammaG = 90;
  wide.params.phiG = 170;
  wide.params.phiGjitter = 10;
  materials.push_back(wide);
  checkNormalisation(materials, views, 2.0, 8);
}

TEST_CASE("uniform strategy pdf integrates to one", "[hair][pdf]") {
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params, shading::BsdfSampling::Uniform);
    for (double thetaODeg : kViewThetas) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, 11);
      const SphereRule rule{compositeRule({-kPi / 2, kPi / 2}, 0.2, 6),
                            compositeRule({-kPi, kPi}, 0.4, 6)};
      const double integral =
          integrateSphere(rule, p.phiO, [&](Vec3 wi) { return bsdf.pdf(p, wi); });
      INFO(mc.name << " theta_o=" << thetaODeg);
      CHECK(std::abs(integral - 1) < 1e-6);  // a constant: exact up to float rounding of 1/(4 pi)
    }
  }
}

TEST_CASE("normalisation check detects TRT reusing the R longitudinal range", "[hair][pdf]") {
  // The pitfall of hair-model.md: reusing R's (A, B) for TRT makes the TRT pdf integrate to
  // 0.88-1.06. The check above must see it, or it proves nothing.
  const HairBsdf bsdf;
  double worst = 0;
  for (double thetaODeg : kViewThetas) {
    HairPoint p = bsdf.prepare(viewDirection(thetaODeg), kHairCs, 11);
    p.longitudinal[2] = p.longitudinal[0];
    const ref::Material m = ref::resolve({}, kHairCs, double(p.phiG) * 180 / ref::kPi);
    const Integrals in = integratePdfs(bsdf, p, sphereRule(m, p.thetaO, ref::radians(4), 6));
    worst = std::max(worst, std::abs(in.lobe[2] - 1));
  }
  INFO("largest |TRT integral - 1| with R's range: " << worst);
  CHECK(worst > 100 * kTolerance);
}
