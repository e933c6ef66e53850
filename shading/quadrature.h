// Gauss-Legendre quadrature: deterministic integrals for tools (albedo) and tests (pdf norms).
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

namespace shading {

struct QuadratureNode {
  double x, weight;
};

// The n-point Gauss-Legendre rule on [a, b]. Nodes are the roots of the Legendre polynomial
// P_n, found by Newton's method from Chebyshev-like guesses; weights 2 / ((1 - x^2) P_n'(x)^2),
// scaled to the interval.
inline std::vector<QuadratureNode> gaussLegendre(int n, double a, double b) {
  std::vector<QuadratureNode> rule;
  rule.reserve(n);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), derivative = 1;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1, p1 = x;  // P_0, P_1; the recurrence runs up to P_n
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    rule.push_back(
        {0.5 * (a + b) + 0.5 * (b - a) * x, (b - a) / ((1 - x * x) * derivative * derivative)});
  }
  return rule;
}

}  // namespace shading
