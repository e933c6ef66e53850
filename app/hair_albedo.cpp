#include "app/hair_albedo.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "shading/quadrature.h"

namespace app {
namespace {

constexpr int kOrder = 8;  // Gauss-Legendre points per panel
// Panels are at most this wide (radians) even for wide lobes: the cos(phi/2) lobes and the
// 1/cos^2(theta_d) factor vary on this scale.
constexpr double kMaxPanel = 2 * std::numbers::pi / 180;

struct Node {
  double x, weight;
};

// Composite rule on [a, b] with `panels` equal panels.
std::vector<Node> compositeRule(double a, double b, int panels) {
  static const std::vector<shading::QuadratureNode> rule = shading::gaussLegendre(kOrder, -1, 1);
  std::vector<Node> nodes;
  nodes.reserve(size_t(panels) * kOrder);
  const double h = (b - a) / panels;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (int k = 0; k < kOrder; ++k)
      nodes.push_back({mid + 0.5 * h * rule[k].x, 0.5 * h * rule[k].weight});
  }
  return nodes;
}

int panelCount(double length, double panelWidth, int refinement) {
  return static_cast<int>(std::ceil(length / panelWidth)) * refinement;
}

}  // namespace

shading::Color directionalAlbedo(const hair::HairBsdf& bsdf, const hair::HairPoint& point,
                                 int refinement) {
  const hair::HairParameters& p = bsdf.parameters();
  const double toRadians = std::numbers::pi / 180;
  // A lobe of width beta in theta_h has width 2 beta in theta_i = 2 theta_h - theta_o.
  const double thetaWidth =
      2 * toRadians * std::min({p.betaR, p.resolvedBetaTT(), p.resolvedBetaTRT()});
  const double phiWidth = toRadians * std::min(p.gammaTT, p.gammaG);
  const double pi = std::numbers::pi;

  const std::vector<Node> theta =
      compositeRule(-pi / 2, pi / 2, panelCount(pi, std::min(kMaxPanel, thetaWidth), refinement));
  // The relative azimuth phi = phi_o - phi_i, with a panel edge at phi = 0.
  const int halfPanels = panelCount(pi, std::min(kMaxPanel, phiWidth), refinement);
  std::vector<Node> phi = compositeRule(-pi, 0, halfPanels);
  const std::vector<Node> positive = compositeRule(0, pi, halfPanels);
  phi.insert(phi.end(), positive.begin(), positive.end());

  double r = 0, g = 0, b = 0;
  for (const Node& t : theta) {
    const double cosTheta = std::cos(t.x);
    double rowR = 0, rowG = 0, rowB = 0;
    for (const Node& f : phi) {
      const auto wi = hair::fibreDirection(float(t.x), float(point.phiO - f.x));
      const shading::Color s = bsdf.f(point, wi);
      rowR += f.weight * s.r;
      rowG += f.weight * s.g;
      rowB += f.weight * s.b;
    }
    // dw = cos(theta) dtheta dphi, times the cos(theta_i) of the integrand.
    const double w = t.weight * cosTheta * cosTheta;
    r += w * rowR;
    g += w * rowG;
    b += w * rowB;
  }
  return {float(r), float(g), float(b)};
}

}  // namespace app
