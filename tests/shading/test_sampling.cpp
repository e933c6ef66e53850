// shading/sampling.h: uniform sphere warp and its density, the power heuristic.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "shading/rng.h"
#include "shading/sampling.h"

using shading::Vec2;
using shading::Vec3;

TEST_CASE("sampleUniformSphere gives unit vectors and its density is 1 over 4 pi",
          "[shading][sampling]") {
  CHECK(double(shading::kUniformSpherePdf) * 4 * 3.14159265358979323846 == Approx(1).epsilon(1e-7));
  const float us[] = {0.0f, 0.25f, 0.5f, 1.0f - 0x1p-24f, 1.0f};
  for (float a : us)
    for (float b : us) {
      const Vec3 w = shading::sampleUniformSphere({a, b});
      INFO("u = (" << a << ", " << b << ")");
      CHECK(shading::isFinite(w));
      CHECK(std::abs(shading::length(w) - 1) < 1e-6f);
    }
  CHECK(shading::sampleUniformSphere({0, 0}).z == 1);
  CHECK(shading::sampleUniformSphere({1, 0}).z == -1);
}

TEST_CASE("sampleUniformSphere is uniform", "[shading][sampling]") {
  // Equal-area cells in (z, phi); chi-square with 799 degrees of freedom: mean 799, sd 40; the
  // bound 960 is p ~ 5e-5.
  constexpr int kZ = 20, kPhi = 40, kN = 1000000;
  std::vector<double> counts(kZ * kPhi, 0);
  shading::Pcg32 rng(5, 6);
  for (int i = 0; i < kN; ++i) {
    const Vec3 w = shading::sampleUniformSphere({rng.nextFloat(), rng.nextFloat()});
    const double phi = std::atan2(double(w.y), double(w.x)) + 3.14159265358979323846;
    const int iz = std::clamp(int((w.z + 1) / 2 * kZ), 0, kZ - 1);
    const int ip = std::clamp(int(phi / (2 * 3.14159265358979323846) * kPhi), 0, kPhi - 1);
    counts[iz * kPhi + ip] += 1;
  }
  const double e = double(kN) / (kZ * kPhi);
  double chi2 = 0;
  for (double c : counts)
    chi2 += (c - e) * (c - e) / e;
  CHECK(chi2 < 960);
}

TEST_CASE("powerHeuristic", "[shading][sampling]") {
  CHECK(shading::powerHeuristic(1, 0) == 1);
  CHECK(shading::powerHeuristic(0, 1) == 0);
  CHECK(shading::powerHeuristic(0, 0) == 0);  // no NaN when both densities vanish
  CHECK(shading::powerHeuristic(2, 1) == Approx(0.8));
  for (float a : {0.1f, 1.0f, 7.0f, 1e10f})
    for (float b : {0.3f, 2.0f, 1e-10f})
      CHECK(shading::powerHeuristic(a, b) + shading::powerHeuristic(b, a) ==
            Approx(1).epsilon(1e-6));
}
