// Per-sample consistency of HairBsdf::sample(): its pdf and f are those of pdf() and eval() at the
// sampled direction, its weight is f cos(theta_i) / pdf, the mixture density is Σ P_X p_X, and
// the lobe label is the lobe that was sampled.
#include <catch2/catch.hpp>

#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

// sample() and pdf()/eval() are documented to compute value and density from the direction
// itself, so they should agree to float rounding.
constexpr double kRelSame = 1e-6;
// Σ P_X p_X recomputed here in double from float terms: a few float roundings.
constexpr double kRelMixture = 1e-5;

// cos(theta_i) of a float direction, computed in double from its normal-plane components (well
// conditioned up to the pole), with the library's documented pole clamp of 1e-4 rad.
double cosThetaOf(Vec3 w) {
  return std::max(std::hypot(double(w.y), double(w.z)), std::sin(1e-4));
}

// Relative tolerance of the weight: the library takes cos(theta_i) as cos(float theta), whose
// relative error is tan(theta) times the float error of theta (~1e-7 rad), large near the poles.
double weightTolerance(Vec3 w) {
  return 1e-5 + 1e-6 / cosThetaOf(w);
}

void checkSamples(const MaterialCase& mc, double thetaODeg, int samples, uint64_t seed, Tally& t) {
  const HairBsdf bsdf(mc.params);
  const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, uint32_t(seed));
  shading::Pcg32 rng(seed, 3);
  const auto where = [&](float uLobe, Vec2 u) {
    return str(mc.name, " theta_o=", thetaODeg, " uLobe=", uLobe, " u=(", u.x, ", ", u.y, "): ");
  };
  for (int n = 0; n < samples; ++n) {
    const float uLobe = rng.nextFloat();
    const Vec2 u{rng.nextFloat(), rng.nextFloat()};
    const hair::HairBsdfSample s = bsdf.sample(p, uLobe, u);
    const shading::BsdfValue v = bsdf.eval(p, s.wi);
    const float pdf = bsdf.pdf(p, s.wi);
    t.check(std::abs(shading::length(s.wi) - 1) < 1e-5f && s.pdf > 0,
            [&] { return str(where(uLobe, u), "wi not unit or pdf ", s.pdf); });
    t.check(closeTo(s.pdf, pdf, kRelSame) && closeTo(s.pdf, v.pdf, kRelSame), [&] {
      return str(where(uLobe, u), "sample pdf ", s.pdf, ", pdf() ", pdf, ", eval pdf ", v.pdf);
    });
    const double cosI = cosThetaOf(s.wi);
    for (int c = 0; c < 3; ++c) {
      t.check(closeTo(s.f[c], v.f[c], kRelSame) && s.f[c] >= 0, [&] {
        return str(where(uLobe, u), "sample f[", c, "] ", s.f[c], ", eval f ", v.f[c]);
      });
      const double w = s.f[c] * cosI / s.pdf;
      t.check(closeTo(s.weight[c], w, weightTolerance(s.wi), 1e-30), [&] {
        return str(where(uLobe, u), "weight[", c, "] ", s.weight[c], ", f cos / pdf ", w);
      });
    }
    // The mixture is Σ P_X p_X with each lobe's own density.
    const hair::HairLobeValues lv = bsdf.lobes(p, s.wi);
    double mixture = 0;
    for (int x = 0; x < hair::kHairLobeCount; ++x)
      mixture += double(p.lobePdf[x]) * lv.pdf[x];
    t.check(closeTo(pdf, mixture, kRelMixture),
            [&] { return str(where(uLobe, u), "pdf ", pdf, ", sum P_X p_X ", mixture); });
    // The label is the lobe whose CDF interval holds uLobe.
    const int x = int(s.lobe);
    const float lo = x == 0 ? 0.0f : p.lobeCdf[x - 1];
    t.check(x < hair::kHairLobeCount && p.lobePdf[x] > 0 && uLobe >= lo && uLobe < p.lobeCdf[x],
            [&] { return str(where(uLobe, u), "label ", hair::lobeName(s.lobe)); });
  }
}

}  // namespace

TEST_CASE("samples agree with eval and pdf at the sampled direction", "[hair][sampling]") {
  uint64_t seed = 300;
  for (const MaterialCase& mc : materialFamily()) {
    Tally t;
    for (double thetaODeg : {-89.0, -80.0, -45.0, 0.0, 30.0, 60.0, 85.0, 89.5})
      checkSamples(mc, thetaODeg, 5000, ++seed, t);
    INFO(mc.name);
    CHECK_TALLY(t);
  }
}

TEST_CASE("mixture pdf equals the lobe densities weighted by the lobe probabilities",
          "[hair][sampling]") {
  shading::Pcg32 rng(8, 8);
  Tally t;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params);
    for (int n = 0; n < 4000; ++n) {
      const Vec3 wo = hair::fibreDirection(3.1f * rng.nextFloat() - 1.55f, 7 * rng.nextFloat());
      const Vec3 wi = hair::fibreDirection(3.1f * rng.nextFloat() - 1.55f, 7 * rng.nextFloat());
      const HairPoint p = bsdf.prepare(wo, mc.cs, rng.nextUint());
      const hair::HairLobeValues lv = bsdf.lobes(p, wi);
      double mixture = 0, probabilities = 0;
      for (int x = 0; x < hair::kHairLobeCount; ++x) {
        mixture += double(p.lobePdf[x]) * lv.pdf[x];
        probabilities += p.lobePdf[x];
      }
      const float pdf = bsdf.pdf(p, wi);
      t.check(closeTo(pdf, mixture, kRelMixture) && closeTo(probabilities, 1, 1e-6) &&
                  closeTo(p.lobeCdf[hair::kHairLobeCount - 1], 1, 0),
              [&] { return str(mc.name, ": pdf ", pdf, ", sum P_X p_X ", mixture); });
    }
  }
  CHECK_TALLY(t);
}

TEST_CASE("single-lobe materials label every sample with that lobe", "[hair][sampling]") {
  struct Single {
    const char* name;
    hair::HairLobe lobe;
    float ir, itt, itrt, ig, kd;
  };
  const Single singles[] = {
      {"R only", hair::HairLobe::R, 1, 0, 0, 2, 0},
      {"TT only", hair::HairLobe::TT, 0, 1, 0, 2, 0},
      {"TRT only (no glint)", hair::HairLobe::TRT, 0, 0, 1, 0, 0},
      {"diffuse only", hair::HairLobe::Diffuse, 0, 0, 0, 2, 0.8f},
  };
  shading::Pcg32 rng(4, 4);
  for (const Single& s : singles) {
    HairParameters params;
    params.Ir = s.ir;
    params.Itt = s.itt;
    params.Itrt = s.itrt;
    params.Ig = s.ig;
    params.Kd = s.kd;
    const HairBsdf bsdf(params);
    Tally t;
    for (double thetaODeg : kViewThetas) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), kHairCs, 1);
      const int x = int(s.lobe);
      t.check(p.lobePdf[x] == 1, [&] { return str(s.name, ": P = ", p.lobePdf[x]); });
      for (int n = 0; n < 5000; ++n) {
        const hair::HairBsdfSample smp =
            bsdf.sample(p, rng.nextFloat(), {rng.nextFloat(), rng.nextFloat()});
        t.check(smp.lobe == s.lobe,
                [&] { return str(s.name, ": sample labelled ", hair::lobeName(smp.lobe)); });
        // With one lobe the mixture is that lobe's density.
        const float lobePdf = bsdf.lobes(p, smp.wi).pdf[x];
        t.check(closeTo(smp.pdf, lobePdf, kRelSame),
                [&] { return str(s.name, ": pdf ", smp.pdf, ", lobe pdf ", lobePdf); });
      }
    }
    INFO(s.name);
    CHECK_TALLY(t);
  }
}

TEST_CASE("lobe labels follow the lobe-choice probabilities", "[hair][sampling]") {
  // With uLobe uniform, lobe X is chosen with probability P_X: binomial counts within 5 sigma.
  shading::Pcg32 rng(6, 6);
  Tally t;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params);
    for (double thetaODeg : {-45.0, 60.0}) {
      const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, 1);
      constexpr int kN = 40000;
      std::array<double, hair::kHairLobeCount> count{};
      for (int n = 0; n < kN; ++n) {
        const auto s = bsdf.sample(p, rng.nextFloat(), {rng.nextFloat(), rng.nextFloat()});
        if (int(s.lobe) < hair::kHairLobeCount) count[int(s.lobe)] += 1;
      }
      for (int x = 0; x < hair::kHairLobeCount; ++x) {
        const double mean = kN * double(p.lobePdf[x]);
        const double sigma = std::sqrt(mean * (1 - p.lobePdf[x]));
        t.check(std::abs(count[x] - mean) <= 5 * sigma + 1e-9, [&] {
          return str(mc.name, " theta_o=", thetaODeg, " lobe ", x, ": ", count[x],
                     " samples, expected ", mean);
        });
      }
    }
  }
  CHECK_TALLY(t);
}

TEST_CASE("uniform sampling labels samples U and has density 1 over 4 pi", "[hair][sampling]") {
  shading::Pcg32 rng(9, 9);
  const HairBsdf bsdf({}, shading::BsdfSampling::Uniform);
  Tally t;
  for (double thetaODeg : kViewThetas) {
    const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), kHairCs, 1);
    for (int n = 0; n < 5000; ++n) {
      const auto s = bsdf.sample(p, rng.nextFloat(), {rng.nextFloat(), rng.nextFloat()});
      const shading::BsdfValue v = bsdf.eval(p, s.wi);
      bool ok = s.lobe == hair::HairLobe::Uniform && s.pdf == shading::kUniformSpherePdf &&
                std::abs(shading::length(s.wi) - 1) < 1e-5f && s.f == v.f;
      for (int c = 0; c < 3; ++c)
        ok = ok &&
             closeTo(s.weight[c], s.f[c] * cosThetaOf(s.wi) / s.pdf, weightTolerance(s.wi), 1e-30);
      t.check(ok, [&] { return str("theta_o=", thetaODeg, " lobe ", hair::lobeName(s.lobe)); });
    }
  }
  CHECK_TALLY(t);
}
