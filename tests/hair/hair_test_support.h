// Shared pieces of the hair BSDF tests: the family of materials and views every statistical test
// runs over, deterministic quadrature on the sphere in (theta, phi) and the (theta, phi) histogram
// of the chi-square tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "hair/hair_bsdf.h"
#include "hair_reference.h"
#include "shading/quadrature.h"
#include "shading/sampling.h"

namespace hairtest {

using hair::HairBsdf;
using hair::HairParameters;
using hair::HairPoint;
using hairref::kPi;
using shading::Color;
using shading::Vec2;
using shading::Vec3;

// A brown hair colour for Cs (the default of Ctt and Ctrt): non-grey, so that colour and
// luminance handling are exercised.
inline constexpr Color kHairCs{0.55f, 0.35f, 0.2f};

struct MaterialCase {
  std::string name;
  HairParameters params;
  Color cs = kHairCs;
};

// The family of hair-model.md / testing.md: defaults, narrow and wide longitudinal lobes, narrow
// and wide TT, a narrow glint, a diffuse lobe, the Cauchy shape, and no R/TRT lobes.
inline std::vector<MaterialCase> materialFamily() {
  std::vector<MaterialCase> family;
  const auto add = [&](std::string name, auto edit) {
    MaterialCase c{std::move(name), HairParameters{}};
    edit(c.params);
    family.push_back(c);
  };
  add("defaults", [](HairParameters&) {});
  add("narrow betaR 2", [](HairParameters& p) { p.betaR = 2; });
  add("wide betaR 20", [](HairParameters& p) { p.betaR = 20; });
  add("gammaTT 5", [](HairParameters& p) { p.gammaTT = 5; });
  add("gammaTT 60", [](HairParameters& p) { p.gammaTT = 60; });
  add("gammaG 5", [](HairParameters& p) { p.gammaG = 5; });
  add("Kd 0.6", [](HairParameters& p) { p.Kd = 0.6f; });
  add("cauchy", [](HairParameters& p) { p.lobeShape = hair::LobeShape::Cauchy; });
  add("cauchy narrow", [](HairParameters& p) {
    p.lobeShape = hair::LobeShape::Cauchy;
    p.betaR = 2;
    p.gammaTT = 5;
    p.gammaG = 5;
  });
  add("IR ITRT 0", [](HairParameters& p) {
    p.Ir = 0;
    p.Itrt = 0;
  });
  return family;
}

// Views theta_o in degrees.
inline constexpr std::array<double, 6> kViewThetas{-80, -45, 0, 30, 60, 85};
// A non-zero view azimuth, so that the relative azimuth phi_o - phi_i is exercised.
inline constexpr double kViewPhi = 0.7;

inline Vec3 viewDirection(double thetaODeg, double phiO = kViewPhi) {
  return hair::fibreDirection(float(hairref::radians(thetaODeg)), float(phiO));
}

// The direction with inclination theta and relative azimuth phiRel = phi_o - phi_i.
inline Vec3 directionAt(double theta, double phiO, double phiRel) {
  return hair::fibreDirection(float(theta), float(hairref::wrap(phiO - phiRel)));
}

// ---------------------------------------------------------------------------------------------
// Quadrature.

struct Rule {
  std::vector<double> x, w;
};

// n-point Gauss-Legendre on [a, b].
inline Rule gaussLegendre(int n, double a, double b) {
  Rule r;
  for (const shading::QuadratureNode& node : shading::gaussLegendre(n, a, b)) {
    r.x.push_back(node.x);
    r.w.push_back(node.weight);
  }
  return r;
}

// Composite Gauss-Legendre over [breaks.front(), breaks.back()]: every interval between two
// consecutive breaks is split into equal panels no wider than maxPanel.
inline Rule compositeRule(std::vector<double> breaks, double maxPanel, int order) {
  std::sort(breaks.begin(), breaks.end());
  Rule r;
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i], b = breaks[i + 1];
    if (!(b - a > 1e-12)) continue;
    const int panels = std::max(1, int(std::ceil((b - a) / maxPanel)));
    for (int k = 0; k < panels; ++k) {
      const Rule g = gaussLegendre(order, a + (b - a) * k / panels, a + (b - a) * (k + 1) / panels);
      r.x.insert(r.x.end(), g.x.begin(), g.x.end());
      r.w.insert(r.w.end(), g.w.begin(), g.w.end());
    }
  }
  return r;
}

// Breaks at a lobe centre and at multiples of its width on either side, inside [lo, hi].
inline void addLobeBreaks(std::vector<double>& breaks, double centre, double width, double lo,
                          double hi) {
  for (double k : {0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0})
    for (double s : {-1.0, 1.0}) {
      const double x = centre + s * k * width;
      if (x > lo && x < hi) breaks.push_back(x);
    }
}

// A product rule on the sphere in (theta_i, phiRel) refined around the lobes of material `m` at
// view theta_o: the longitudinal lobes (width 2 beta centred at theta_i = 2 alpha - theta_o), the
// glint at phi = ±phiG, TT at phi = ±pi, and the kinks of |phi| at 0.
struct SphereRule {
  Rule theta, phi;  // phi is the relative azimuth in [-pi, pi]
};
inline SphereRule sphereRule(const hairref::Material& m, double thetaO, double maxPanel,
                             int order) {
  std::vector<double> tb{-kPi / 2, kPi / 2};
  for (int x = 0; x < 3; ++x)
    addLobeBreaks(tb, 2 * m.alpha[x] - thetaO, 2 * m.beta[x], -kPi / 2, kPi / 2);
  std::vector<double> pb{-kPi, 0, kPi};
  for (double s : {-1.0, 1.0}) {
    addLobeBreaks(pb, s * m.phiG, m.gammaG, -kPi, kPi);
    addLobeBreaks(pb, s * kPi, m.gammaTT, -kPi, kPi);
  }
  return {compositeRule(tb, maxPanel, order), compositeRule(pb, maxPanel, order)};
}

// ∫ g(wi) dω over the sphere, with g evaluated at the float direction of each node.
inline double integrateSphere(const SphereRule& rule, double phiO,
                              const std::function<double(Vec3)>& g) {
  double sum = 0;
  for (size_t j = 0; j < rule.theta.x.size(); ++j) {
    const double theta = rule.theta.x[j];
    const double wt = rule.theta.w[j] * std::cos(theta);  // dω = cos(theta) dtheta dphi
    double row = 0;
    for (size_t k = 0; k < rule.phi.x.size(); ++k)
      row += rule.phi.w[k] * g(directionAt(theta, phiO, rule.phi.x[k]));
    sum += wt * row;
  }
  return sum;
}

// ---------------------------------------------------------------------------------------------
// The (theta_i, phiRel) histogram of the chi-square tests, in the fibre frame. theta cells are
// equal in theta (not in sin theta) so that the narrow longitudinal lobes get resolution at every
// view and the pole cells do not shrink.
struct AngleGrid {
  int nTheta, nPhi;
  double phiO;

  int cells() const { return nTheta * nPhi; }
  double thetaLo(int i) const { return -kPi / 2 + kPi * i / nTheta; }
  double phiLo(int k) const { return -kPi + 2 * kPi * k / nPhi; }
  // -1 for a direction that is not finite.
  int cellOf(Vec3 wi) const {
    if (!shading::isFinite(wi)) return -1;
    const double theta = hairref::thetaOf(wi);
    const double phi = hairref::wrap(phiO - hairref::phiOf(wi));
    const int i = std::clamp(int(std::floor((theta + kPi / 2) / kPi * nTheta)), 0, nTheta - 1);
    const int k = std::clamp(int(std::floor((phi + kPi) / (2 * kPi) * nPhi)), 0, nPhi - 1);
    return i * nPhi + k;
  }
};

// Expected counts of `samples` draws from the solid-angle density `pdf`: the density integrated
// over every cell with an order x order Gauss-Legendre rule per cell.
inline std::vector<double> expectedCounts(const AngleGrid& grid, double samples, int order,
                                          const std::function<double(Vec3)>& pdf) {
  std::vector<double> expected(grid.cells());
  const Rule unitRule = gaussLegendre(order, 0, 1);
  const double dTheta = kPi / grid.nTheta, dPhi = 2 * kPi / grid.nPhi;
  for (int i = 0; i < grid.nTheta; ++i)
    for (int k = 0; k < grid.nPhi; ++k) {
      double sum = 0;
      for (int a = 0; a < order; ++a) {
        const double theta = grid.thetaLo(i) + dTheta * unitRule.x[a];
        const double wt = unitRule.w[a] * dTheta * std::cos(theta);
        for (int b = 0; b < order; ++b) {
          const double phi = grid.phiLo(k) + dPhi * unitRule.x[b];
          sum += wt * unitRule.w[b] * dPhi * pdf(directionAt(theta, grid.phiO, phi));
        }
      }
      expected[i * grid.nPhi + k] = samples * sum;
    }
  return expected;
}

// The integrals over every cell of K densities at once (one call of `densities` per node), with
// an order x order Gauss-Legendre rule per cell.
template <size_t K>
std::vector<std::array<double, K>> cellIntegrals(
    const AngleGrid& grid, int order, const std::function<std::array<double, K>(Vec3)>& densities) {
  std::vector<std::array<double, K>> out(grid.cells());
  const Rule unitRule = gaussLegendre(order, 0, 1);
  const double dTheta = kPi / grid.nTheta, dPhi = 2 * kPi / grid.nPhi;
  for (int i = 0; i < grid.nTheta; ++i)
    for (int k = 0; k < grid.nPhi; ++k) {
      std::array<double, K>& sum = out[i * grid.nPhi + k];
      for (int a = 0; a < order; ++a) {
        const double theta = grid.thetaLo(i) + dTheta * unitRule.x[a];
        const double wt = unitRule.w[a] * dTheta * std::cos(theta);
        for (int b = 0; b < order; ++b) {
          const double phi = grid.phiLo(k) + dPhi * unitRule.x[b];
          const std::array<double, K> d = densities(directionAt(theta, grid.phiO, phi));
          for (size_t j = 0; j < K; ++j)
            sum[j] += wt * unitRule.w[b] * dPhi * d[j];
        }
      }
    }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The library against the double reference.

// Relative tolerance of eval/pdf against the reference (the brief's 1e-4). The library computes
// in float32: angles carry ~1e-7 relative error, the Gaussian exponent y ~1e-7 y, cos^2 theta_d
// loses ~1e-7 absolute to cancellation; all well below 1e-4 for |theta| < 89 degrees.
inline constexpr double kRefRel = 1e-4;
// Below ~1e-38 float32 values are denormal (few significant bits) or flushed to zero, so relative
// comparison is meaningless there; 1e-30 is 30 orders below the lobe peaks (~1), too small to
// hide a real error.
inline constexpr double kRefFloor = 1e-30;
// The library receives float directions and works with float angles: its theta and relative
// azimuth carry a few float ulps of error (an ulp of pi is 2.4e-7 rad). Where a value is
// ill-conditioned (cos(phi/2) near phi = +-pi, where it vanishes linearly, and far Gaussian
// tails) no float implementation can reach 1e-4 relative, so each value is allowed, on top of
// kRefRel, the change that an error of kAngleError in any one angle makes in the reference.
inline constexpr double kAngleError = 1e-6;  // rad, about 4 ulps of pi

// Everything the reference says about one pair of directions, as a flat list of numbers:
// S (3 channels), the mixture pdf, then per lobe f (3 channels) and pdf.
inline std::vector<double> referenceValues(const hairref::Material& m, const hairref::Angles& a) {
  std::vector<double> v;
  const hairref::Rgb s = hairref::bsdf(m, a);
  for (double x : {s.r, s.g, s.b, hairref::mixturePdf(m, a)})
    v.push_back(x);
  const auto f = hairref::lobeValues(m, a);
  const auto p = hairref::lobePdfs(m, a);
  for (int x = 0; x < hairref::kLobeCount; ++x)
    for (double y : {f[x].r, f[x].g, f[x].b, p[x]})
      v.push_back(y);
  return v;
}

// The tolerance of each of referenceValues(m, a) = v for a float implementation.
inline std::vector<double> referenceTolerance(const hairref::Material& m, const hairref::Angles& a,
                                              const std::vector<double>& v) {
  std::vector<double> tol(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    tol[i] = kRefRel * std::abs(v[i]) + kRefFloor;
  for (int angle = 0; angle < 3; ++angle)
    for (double s : {-1.0, 1.0}) {
      hairref::Angles b = a;
      (angle == 0 ? b.thetaO : angle == 1 ? b.thetaI : b.phi) += s * kAngleError;
      const std::vector<double> w = referenceValues(m, b);
      for (size_t i = 0; i < v.size(); ++i)
        tol[i] += std::abs(w[i] - v[i]) / 2;
    }
  return tol;
}

// ---------------------------------------------------------------------------------------------
// Comparisons.

// |got - want| <= rel |want| + absFloor.
inline bool closeTo(double got, double want, double rel, double absFloor = 0) {
  return std::isfinite(got) && std::abs(got - want) <= rel * std::abs(want) + absFloor;
}

inline double lum(Color c) {
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

}  // namespace hairtest
