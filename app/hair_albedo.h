// Directional albedo of the hair BSDF by deterministic quadrature, the reference that sampled
// estimates are checked against (testing.md, "estimator consistency").
#pragma once

#include "hair/hair_bsdf.h"
#include "shading/color.h"

namespace app {

// rho(wo) = integral over the sphere of S(wi, wo) cos(theta_i) dw_i
//         = integral of S cos^2(theta_i) dtheta_i dphi_i,
// by composite Gauss-Legendre quadrature in (theta_i, phi_i). Panels are narrower than the
// narrowest lobe of the material, and a panel edge sits on every kink of the integrand (phi = 0
// and +-pi, where |phi| enters), so that the result is accurate to about 1e-6 relative.
// `refinement` divides every panel further (1 = the default rule), for convergence checks.
shading::Color directionalAlbedo(const hair::HairBsdf& bsdf, const hair::HairPoint& point,
                                 int refinement = 1);

}  // namespace app
