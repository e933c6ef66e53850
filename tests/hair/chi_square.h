// Statistics for sampling tests: the chi-square goodness-of-fit test of Mitsuba 3
// (mitsuba/python/chi2.py): cells sorted by expected count, cells expecting fewer than 5 pooled,
// any sample in a cell expecting exactly 0 is a failure; the p-value is the chi-square survival
// function, implemented here through the regularised incomplete gamma function.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace hairtest {

// Regularised lower incomplete gamma P(a, x) by its power series (converges for x < a + 1).
inline double gammaPSeries(double a, double x) {
  double term = 1 / a, sum = term;
  for (int n = 1; n < 1000000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Regularised upper incomplete gamma Q(a, x) by its continued fraction (modified Lentz; converges
// for x > a + 1).
inline double gammaQContinuedFraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

// Q(a, x) = Γ(a, x) / Γ(a), for a > 0, x >= 0.
inline double regularizedGammaQ(double a, double x) {
  if (!(a > 0) || !(x >= 0)) return std::nan("");
  if (x == 0) return 1;
  if (x < a + 1) return 1 - gammaPSeries(a, x);
  return gammaQContinuedFraction(a, x);
}

// P(X >= x) for X chi-square distributed with `dof` degrees of freedom.
inline double chiSquareSurvival(double x, double dof) {
  return regularizedGammaQ(dof / 2, x / 2);
}

// Per-test significance that keeps the family-wise rate at `alpha` over `tests` independent tests.
inline double sidakSignificance(double alpha, int tests) {
  return 1 - std::pow(1 - alpha, 1.0 / tests);
}

// z such that P(|Z| > z) = alpha for a standard normal Z (bisection on erfc).
inline double twoSidedNormalQuantile(double alpha) {
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct ChiSquareResult {
  double statistic = 0;
  int dof = 0;
  double pValue = 0;
  int cellsPooled = 0;         // cells merged into the pool because they expected < 5
  double zeroCellSamples = 0;  // samples that landed in cells expecting exactly 0
  double totalObserved = 0, totalExpected = 0;

  std::string summary() const {
    std::ostringstream s;
    s << "chi2 = " << statistic << ", dof = " << dof << ", p = " << pValue << ", pooled cells "
      << cellsPooled << ", samples in zero cells " << zeroCellSamples << ", observed "
      << totalObserved << ", expected " << totalExpected;
    return s.str();
  }
};

// Pearson's chi-square of observed against expected counts, with Mitsuba 3's pooling.
inline ChiSquareResult chiSquareTest(const std::vector<double>& observed,
                                     const std::vector<double>& expected, double minExpected = 5) {
  ChiSquareResult r;
  std::vector<size_t> order(expected.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return expected[a] < expected[b]; });
  double pooledObs = 0, pooledExp = 0;
  for (size_t i : order) {
    r.totalObserved += observed[i];
    r.totalExpected += expected[i];
    if (expected[i] == 0) {
      r.zeroCellSamples += observed[i];
    } else if (expected[i] < minExpected || (pooledExp > 0 && pooledExp < minExpected)) {
      // Cells expecting too little, and then larger ones until the pool expects enough.
      pooledObs += observed[i];
      pooledExp += expected[i];
      ++r.cellsPooled;
    } else {
      const double d = observed[i] - expected[i];
      r.statistic += d * d / expected[i];
      ++r.dof;
    }
  }
  if (pooledExp > 0) {
    const double d = pooledObs - pooledExp;
    r.statistic += d * d / pooledExp;
    ++r.dof;
  }
  --r.dof;  // the counts sum to the sample count
  r.pValue = r.dof > 0 ? chiSquareSurvival(r.statistic, r.dof) : 1.0;
  return r;
}

}  // namespace hairtest
