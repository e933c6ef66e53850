// Estimator consistency (pbrt's SamplingConsistency): ∫ f L cos(theta_i) dω for a non-trivial
// incident radiance L, estimated by importance sampling, by uniform sampling and by deterministic
// quadrature, must agree within a few standard errors (computed from the samples). With L = 1 this
// is the directional albedo.
#include <catch2/catch.hpp>
#include <iostream>

#include "chi_square.h"
#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

using Radiance = std::function<double(Vec3)>;
using Rgb3 = std::array<double, 3>;

struct Lighting {
  const char* name;
  Radiance L;
};

// Incident radiance functions in the fibre frame (absolute azimuth, so the view azimuth matters).
std::vector<Lighting> lightings() {
  const Vec3 d = shading::normalize({0.3f, 0.8f, -0.5f});
  return {
      {"constant (albedo)", [](Vec3) { return 1.0; }},
      {"1 + sin(3 phi) cos(theta) / 2",
       [](Vec3 w) { return 1 + 0.5 * std::sin(3 * ref::phiOf(w)) * std::cos(ref::thetaOf(w)); }},
      {"environment lobe", [d](Vec3 w) { return 0.2 + std::exp(4 * (double(dot(d, w)) - 1)); }},
  };
}

struct Estimate {
  Rgb3 mean{}, standardError{};
};

// Estimates of ∫ f L_k cos dω for every lighting k from the same n samples.
std::vector<Estimate> sampled(const HairBsdf& bsdf, const HairPoint& p,
                              const std::vector<Lighting>& ls, long n, uint64_t seed) {
  shading::Pcg32 rng(seed, 17);
  std::vector<Rgb3> sum(ls.size()), sum2(ls.size());
  for (long i = 0; i < n; ++i) {
    const float uLobe = rng.nextFloat();
    const Vec2 u{rng.nextFloat(), rng.nextFloat()};
    const hair::HairBsdfSample s = bsdf.sample(p, uLobe, u);
    for (size_t k = 0; k < ls.size(); ++k) {
      const double l = ls[k].L(s.wi);
      for (int c = 0; c < 3; ++c) {
        const double y = double(s.weight[c]) * l;
        sum[k][c] += y;
        sum2[k][c] += y * y;
      }
    }
  }
  std::vector<Estimate> e(ls.size());
  for (size_t k = 0; k < ls.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      e[k].mean[c] = sum[k][c] / n;
      const double variance =
          std::max(0.0, (sum2[k][c] / n - e[k].mean[c] * e[k].mean[c]) * n / (n - 1));
      e[k].standardError[c] = std::sqrt(variance / n);
    }
  return e;
}

// ∫ f L_k cos dω by quadrature, for every lighting k.
std::vector<Rgb3> quadrature(const HairBsdf& bsdf, const HairPoint& p, const SphereRule& rule,
                             const std::vector<Lighting>& ls) {
  std::vector<Rgb3> sum(ls.size());
  for (size_t j = 0; j < rule.theta.x.size(); ++j) {
    const double theta = rule.theta.x[j];
    const double wt = rule.theta.w[j] * std::cos(theta) * std::cos(theta);  // cos dω
    for (size_t k = 0; k < rule.phi.x.size(); ++k) {
      const Vec3 wi = directionAt(theta, p.phiO, rule.phi.x[k]);
      const Color f = bsdf.f(p, wi);
      for (size_t l = 0; l < ls.size(); ++l) {
        const double w = wt * rule.phi.w[k] * ls[l].L(wi);
        for (int c = 0; c < 3; ++c)
          sum[l][c] += w * f[c];
      }
    }
  }
  return sum;
}

Rgb3 albedoByQuadrature(const HairBsdf& bsdf, const HairPoint& p, const SphereRule& rule) {
  return quadrature(bsdf, p, rule, {{"constant", [](Vec3) { return 1.0; }}})[0];
}

void checkConsistency(const std::vector<double>& views, long samples, double maxPanelDeg) {
  const std::vector<Lighting> ls = lightings();
  const std::vector<MaterialCase> family = materialFamily();
  // Šidák over every comparison (configurations x lightings x channels x 2 strategies): the
  // channels are strongly correlated, so this is conservative.
  const int comparisons = int(family.size() * views.size() * ls.size() * 3 * 2);
  const double z = twoSidedNormalQuantile(sidakSignificance(0.01, comparisons));
  // Quadrature error (~1e-7) and float summation: negligible against the standard errors.
  constexpr double kQuadratureRel = 1e-5;
  Tally t;
  double worstZ = 0;
  uint64_t seed = 40;
  for (const MaterialCase& mc : family) {
    const HairBsdf importance(mc.params), uniform(mc.params, shading::BsdfSampling::Uniform);
    for (double thetaODeg : views) {
      const HairPoint p = importance.prepare(viewDirection(thetaODeg), mc.cs, 21);
      const HairPoint pu = uniform.prepare(viewDirection(thetaODeg), mc.cs, 21);
      const ref::Material m = ref::resolve(mc.params, mc.cs, double(p.phiG) * 180 / kPi);
      const SphereRule rule = sphereRule(m, p.thetaO, ref::radians(maxPanelDeg), 6);
      const std::vector<Rgb3> q = quadrature(importance, p, rule, ls);
      const std::vector<Estimate> is = sampled(importance, p, ls, samples, ++seed);
      const std::vector<Estimate> us = sampled(uniform, pu, ls, samples, ++seed);
      for (size_t k = 0; k < ls.size(); ++k)
        for (int c = 0; c < 3; ++c)
          for (const auto& [name, e] :
               {std::pair{"importance", is[k]}, std::pair{"uniform", us[k]}}) {
            const double diff = std::abs(e.mean[c] - q[k][c]);
            worstZ = std::max(worstZ, diff / e.standardError[c]);
            t.check(diff <= z * e.standardError[c] + kQuadratureRel * q[k][c], [&] {
              return str(mc.name, " theta_o=", thetaODeg, " ", ls[k].name, " channel ", c, ": ",
                         name, " ", e.mean[c], " +- ", e.standardError[c], ", quadrature ",
                         q[k][c]);
            });
          }
    }
  }
  std::cout << "estimator consistency: " << comparisons << " comparisons at " << z
            << " standard errors, largest |estimate - quadrature| / SE = " << worstZ << "\n";
  CHECK_TALLY(t);
}

}  // namespace

TEST_CASE("importance uniform and quadrature estimates agree", "[hair][estimator]") {
  checkConsistency({-45, 0, 60}, 100000, 3);
}

TEST_CASE("importance uniform and quadrature estimates agree with many samples",
          "[hair][estimator][slow]") {
  checkConsistency({kViewThetas.begin(), kViewThetas.end()}, 1000000, 2);
}

TEST_CASE("quadrature albedo matches the reference albedo", "[hair][estimator]") {
  // The same rule applied to HairBsdf::f and to the double reference; the pointwise agreement is
  // 1e-4 relative (test_reference.cpp), so the integrals agree to 1e-4 as well.
  Tally t;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params);
    for (double thetaODeg : kViewThetas) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, 21);
      const ref::Material m = ref::resolve(mc.params, mc.cs, double(p.phiG) * 180 / kPi);
      const SphereRule rule = sphereRule(m, p.thetaO, ref::radians(4), 6);
      const Rgb3 lib = albedoByQuadrature(bsdf, p, rule);
      Rgb3 want{};
      for (size_t j = 0; j < rule.theta.x.size(); ++j)
        for (size_t k = 0; k < rule.phi.x.size(); ++k) {
          const double thetaI = rule.theta.x[j];
          const ref::Rgb s = ref::bsdf(m, {double(p.thetaO), thetaI, rule.phi.x[k]});
          const double w = rule.theta.w[j] * rule.phi.w[k] * std::cos(thetaI) * std::cos(thetaI);
          for (int c = 0; c < 3; ++c)
            want[c] += w * s[c];
        }
      for (int c = 0; c < 3; ++c)
        t.check(closeTo(lib[c], want[c], 1e-4), [&] {
          return str(mc.name, " theta_o=", thetaODeg, " channel ", c, ": albedo ", lib[c],
                     ", reference ", want[c]);
        });
    }
  }
  CHECK_TALLY(t);
}

TEST_CASE("diffuse lobe albedo is Kd Cs", "[hair][estimator]") {
  // hair-model.md: Kd Cs / pi^2 has directional albedo exactly Kd Cs, as ∫ cos dω = pi^2.
  HairParameters params;
  params.Ir = params.Itt = params.Itrt = 0;
  params.Kd = 0.7f;
  const HairBsdf bsdf(params);
  for (double thetaODeg : kViewThetas) {
    const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), kHairCs, 1);
    const SphereRule rule{compositeRule({-kPi / 2, kPi / 2}, 0.2, 6),
                          compositeRule({-kPi, kPi}, 0.4, 6)};
    const Rgb3 a = albedoByQuadrature(bsdf, p, rule);
    for (int c = 0; c < 3; ++c)
      CHECK(a[c] == Approx(0.7 * kHairCs[c]).epsilon(1e-6));
  }
}

TEST_CASE("albedo of the default white material as documented", "[hair][estimator]") {
  // hair-model.md: "with unit intensities the directional albedo is about 9 at theta_o = 0 and
  // grows toward grazing". Printed for the record; asserted loosely because "about 9" is prose:
  // within 10%, and growing from 0 to 60 to 85 degrees.
  const HairBsdf bsdf;
  const Color white{1, 1, 1};
  std::vector<double> albedo;
  for (double thetaODeg : {0.0, 30.0, 60.0, 85.0}) {
    const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), white, 21);
    const ref::Material m = ref::resolve({}, white, double(p.phiG) * 180 / kPi);
    const Rgb3 a = albedoByQuadrature(bsdf, p, sphereRule(m, p.thetaO, ref::radians(3), 6));
    albedo.push_back(a[1]);
    std::cout << "default white material: albedo at theta_o = " << thetaODeg << " is " << a[1]
              << "\n";
  }
  CHECK(albedo[0] == Approx(9).epsilon(0.1));
  CHECK(albedo[2] > albedo[0]);
  CHECK(albedo[3] > albedo[2]);
}
