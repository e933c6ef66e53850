// Bounded importance weights. The ISHair weight W = S cos(theta_i) / p is not 1 (the model is not
// energy conserving and a Cauchy is not a Gaussian) but it is bounded (hair-model.md §4).
//
// The bound asserted here: W = Σ_X a_X / Σ_X b_X with a_X = f_X cos(theta_i) and b_X = P_X p_X,
// and a ratio of sums is at most the largest ratio of terms. For one lobe,
//   a_X / b_X = C_X I_X (shape_theta / p_theta) (shape_phi / p_phi) (cos^2 theta_i / cos^2 theta_d)
//               / P_X
// with cos^2 theta_i / cos^2 theta_d <= 4; a unit-height Gaussian of width w over the Cauchy
// density of the same centre and scale k w, truncated to an angular range R, is at most
// R w e^{-u^2/2} (u^2 + k^2) / k, whose largest value is 2 e^{-(2 - k^2)/2} / k times R w (for
// k^2 < 2): 2/√e = 1.2131 for k = 1, 1.3362 for the longitudinal lobes' k = 1/√2 (exactly R w
// for lobeshape "cauchy"); in theta_i (theta_h scaled by 2) that is 2 R beta times the factor;
// cos(phi/2) over its density cos(phi/2)/4 is 4; TT's azimuthal Gaussian
// over its density is <= 1.2131 C_TT gamma_TT, the glint's <= 1.2131 * 2 (C_G - D_G) gamma_G; the
// diffuse lobe's weight is Kd Cs / P_D. This is a strict upper bound (not a fit), so it is
// asserted with only a 1% margin for float rounding; it is loose in practice (see the printout).
#include <algorithm>
#include <catch2/catch.hpp>
#include <iostream>

#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

// The largest ratio of a unit-height Gaussian of width w to the density of a Cauchy of scale k w
// with the same centre, in units of w (untruncated; see above).
double gaussianOverCauchy(double k) {
  return 2 * std::exp(-(2 - k * k) / 2) / k;
}

double weightBound(const ref::Material& m, const HairPoint& p) {
  const double ratio = m.cauchy ? 1.0 : gaussianOverCauchy(1);
  const double longitudinalRatio = m.cauchy ? 1.0 : gaussianOverCauchy(1 / std::sqrt(2.0));
  const double theta = p.thetaO;
  const auto longitudinal = [&](int x) {
    return longitudinalRatio * 2 * ref::longitudinalRange(m, x, theta) * m.beta[x];
  };
  constexpr double kCos2Ratio = 4;
  std::array<double, ref::kLobeCount> bound{};
  bound[ref::kR] = ref::luminance(m.cR) * m.iR * longitudinal(ref::kR) * 4 * kCos2Ratio;
  bound[ref::kTT] = ref::luminance(m.cTT) * m.iTT * longitudinal(ref::kTT) *
                    (ratio * ref::ttAzimuthNorm(m) * m.gammaTT) * kCos2Ratio;
  bound[ref::kTRT] = ref::luminance(m.cTRT) * m.iTRT * longitudinal(ref::kTRT) * 4 * kCos2Ratio;
  bound[ref::kG] = ref::luminance(m.cTRT) * m.iTRT * m.iG * longitudinal(ref::kTRT) *
                   (ratio * 2 * ref::glintAzimuthRange(m) * m.gammaG) * kCos2Ratio;
  bound[ref::kD] = m.kd * ref::luminance(m.cs);
  double worst = 0;
  for (int x = 0; x < ref::kLobeCount; ++x)
    if (p.lobePdf[x] > 0) worst = std::max(worst, bound[x] / p.lobePdf[x]);
  return worst;
}

struct WeightStats {
  double max = 0, p999 = 0, mean = 0, bound = 0;
};

WeightStats measure(const MaterialCase& mc, double thetaODeg, long n, uint64_t seed) {
  const HairBsdf bsdf(mc.params);
  const HairPoint p = bsdf.prepare(viewDirection(thetaODeg), mc.cs, 3);
  const ref::Material m = ref::resolve(mc.params, mc.cs, double(p.phiG) * 180 / kPi);
  shading::Pcg32 rng(seed, 1);
  std::vector<double> w(n);
  double sum = 0;
  for (long i = 0; i < n; ++i) {
    const float uLobe = rng.nextFloat();
    const Vec2 u{rng.nextFloat(), rng.nextFloat()};
    w[i] = lum(bsdf.sample(p, uLobe, u).weight);
    sum += w[i];
  }
  WeightStats s;
  s.max = *std::max_element(w.begin(), w.end());
  const long k = long(0.999 * (n - 1));
  std::nth_element(w.begin(), w.begin() + k, w.end());
  s.p999 = w[k];
  s.mean = sum / n;
  s.bound = weightBound(m, p);
  return s;
}

void checkWeights(long n, bool printAll) {
  Tally t;
  uint64_t seed = 90;
  for (const MaterialCase& mc : materialFamily()) {
    const bool print = printAll || mc.name == "defaults";
    if (print)
      std::cout << "importance weight luminance, " << mc.name << " (Cs = brown), " << n
                << " samples per view:\n";
    for (double thetaODeg : {-89.0, -80.0, -45.0, 0.0, 30.0, 60.0, 85.0, 89.0}) {
      const WeightStats s = measure(mc, thetaODeg, n, ++seed);
      if (print)
        std::cout << "  theta_o = " << thetaODeg << ": max " << s.max << ", 99.9% " << s.p999
                  << ", mean " << s.mean << ", bound " << s.bound << "\n";
      t.check(std::isfinite(s.max) && s.max <= 1.01 * s.bound, [&] {
        return str(mc.name, " theta_o=", thetaODeg, ": max weight ", s.max, " > bound ", s.bound);
      });
    }
  }
  CHECK_TALLY(t);
}

}  // namespace

TEST_CASE("importance weights are bounded", "[hair][weights]") {
  checkWeights(100000, false);
}

TEST_CASE("importance weights are bounded with many samples", "[hair][weights][slow]") {
  checkWeights(2000000, true);
}
