// shading/spherical_triangle.h: solid angles against closed forms, and directions uniform in
// them (a chi-square test on sub-triangles, each expecting its own solid angle's share).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "shading/rng.h"
#include "shading/spherical_triangle.h"
#include "tests/hair/chi_square.h"

using shading::SphericalTriangle;
using shading::Vec2;
using shading::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Triangle {
  Vec3 v0, v1, v2;
  // The point with barycentric coordinates (b1, b2) toward v1 and v2.
  Vec3 at(double b1, double b2) const {
    const auto mix = [&](float a, float b, float c) {
      return static_cast<float>(a + b1 * (double(b) - a) + b2 * (double(c) - a));
    };
    return {mix(v0.x, v1.x, v2.x), mix(v0.y, v1.y, v2.y), mix(v0.z, v1.z, v2.z)};
  }
};

// Where the ray from p along w meets the triangle's plane, as barycentric coordinates (b1, b2),
// in double precision.
std::array<double, 2> barycentricAlong(const Triangle& t, Vec3 p, Vec3 w) {
  using D = std::array<double, 3>;
  const auto d = [](Vec3 a, Vec3 b) {
    return D{double(a.x) - b.x, double(a.y) - b.y, double(a.z) - b.z};
  };
  const auto cross = [](D a, D b) {
    return D{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto dot = [](D a, D b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const D e1 = d(t.v1, t.v0), e2 = d(t.v2, t.v0), dir{w.x, w.y, w.z}, tv = d(p, t.v0);
  const D pv = cross(dir, e2), qv = cross(tv, e1);
  const double inv = 1 / dot(e1, pv);
  return {dot(tv, pv) * inv, dot(dir, qv) * inv};
}

struct Case {
  std::string name;
  Triangle triangle;
  Vec3 p;
};

std::vector<Case> cases() {
  return {
      {"near and facing", {{-1, -1, 1}, {1, -0.5f, 1}, {0, 1, 1}}, {0, 0, 0}},
      {"thin and obtuse", {{-2, 0, 1}, {2, 0, 1}, {0.3f, 0.2f, 1.2f}}, {0.1f, -0.3f, 0}},
      {"seen nearly edge-on", {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}}, {3, 0.5f, 0.02f}},
      {"almost a hemisphere", {{-5, -5, 0}, {5, -5, 0}, {0, 6, 0}}, {0.1f, 0.2f, 0.05f}},
      {"small and far", {{0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0}}, {3, 4, 10}},
  };
}

}  // namespace

TEST_CASE("SphericalTriangle: solid angles match closed forms", "[shading][sampling]") {
  // The vertices are floats, the arithmetic double.
  constexpr double kDouble = 1e-12;
  // An octant of the sphere.
  CHECK(SphericalTriangle({}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}).solidAngle() ==
        Approx(kPi / 2).epsilon(kDouble));
  CHECK(SphericalTriangle({}, {0, 0, 2}, {0, 3, 0}, {4, 0, 0}).solidAngle() ==
        Approx(kPi / 2).epsilon(kDouble));
  // A square of half-side a at distance d over its centre, as two triangles:
  // 4 asin(a^2 / (a^2 + d^2)) (2 pi / 3 for a = d).
  const auto square = [](float a, float d) {
    const Vec3 p{0, 0, -d};
    return SphericalTriangle(p, {-a, -a, 0}, {a, -a, 0}, {a, a, 0}).solidAngle() +
           SphericalTriangle(p, {-a, -a, 0}, {a, a, 0}, {-a, a, 0}).solidAngle();
  };
  CHECK(square(0.5f, 0.5f) == Approx(2 * kPi / 3).epsilon(kDouble));
  const double d = 0.01f;  // as the float it is
  CHECK(square(0.5f, 0.01f) == Approx(4 * std::asin(0.25 / (0.25 + d * d))).epsilon(kDouble));
  // Small and far: area * cos / distance^2, to the triangle's angular size squared.
  const double far = SphericalTriangle({0, 0, 1000}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).solidAngle();
  CHECK(far == Approx(0.5 / 1e6).epsilon(1e-5));
  // From its plane, on it or beside it: nothing.
  CHECK(SphericalTriangle({0.2f, 0.2f, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).solidAngle() == 0);
  CHECK(SphericalTriangle({5, 5, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).solidAngle() == 0);
  // The vertices' order and the side they are seen from do not matter.
  const double a = SphericalTriangle({0.3f, 0.1f, 2}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).solidAngle();
  CHECK(SphericalTriangle({0.3f, 0.1f, 2}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}).solidAngle() ==
        Approx(a).epsilon(kDouble));
  CHECK(SphericalTriangle({0.3f, 0.1f, -2}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).solidAngle() ==
        Approx(a).epsilon(kDouble));
}

TEST_CASE("solidAngleOfTriangle is SphericalTriangle's solid angle to the last bit",
          "[shading][sampling]") {
  // A light's hit() sums the one and its sampling the other: MIS needs the same density.
  for (const Case& c : cases()) {
    const Triangle& t = c.triangle;
    INFO(c.name);
    CHECK(shading::solidAngleOfTriangle(c.p, t.v0, t.v1, t.v2) ==
          SphericalTriangle(c.p, t.v0, t.v1, t.v2).solidAngle());
  }
  CHECK(shading::solidAngleOfTriangle({0.2f, 0.2f, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}) == 0);
}

TEST_CASE("SphericalTriangle: samples are unit directions through the triangle",
          "[shading][sampling]") {
  const float edge = 0x1.fffffep-1f;
  const float us[] = {0.0f, 1e-6f, 0.25f, 0.5f, 0.75f, 1 - 1e-6f, edge};
  for (const Case& c : cases()) {
    const Triangle& t = c.triangle;
    const SphericalTriangle spherical(c.p, t.v0, t.v1, t.v2);
    for (float a : us)
      for (float b : us) {
        const Vec3 w = spherical.sample({a, b});
        INFO(c.name << ", u = (" << a << ", " << b << ")");
        REQUIRE(shading::isFinite(w));
        CHECK(std::abs(shading::length(w) - 1) < 1e-6f);
        // Through the triangle, to within the float rounding of the direction: 6e-8 radians,
        // which from 11 units away is 7e-5 of the small triangle's size.
        const auto [b1, b2] = barycentricAlong(t, c.p, w);
        constexpr double kSlack = 1e-3;
        CHECK(b1 >= -kSlack);
        CHECK(b2 >= -kSlack);
        CHECK(b1 + b2 <= 1 + kSlack);
      }
  }
}

TEST_CASE("SphericalTriangle: samples are uniform in solid angle (chi-square)",
          "[shading][sampling]") {
  // The triangle cut into n^2 sub-triangles by a barycentric grid; each expects its own share of
  // the solid angle, which differs from its share of the area by up to 10^3 in these cases.
  constexpr int kN = 16, kSamples = 200000;
  const std::vector<Case> all = cases();
  const double alpha = hairtest::sidakSignificance(0.01, static_cast<int>(all.size()));
  for (const Case& c : all) {
    const Triangle& t = c.triangle;
    const SphericalTriangle spherical(c.p, t.v0, t.v1, t.v2);
    // Cell (i, j, up) has the barycentric corners (i, j), (i + 1, j), (i, j + 1) over n when up,
    // else (i + 1, j), (i + 1, j + 1), (i, j + 1).
    const auto cell = [](int i, int j, bool up) { return (i * kN + j) * 2 + (up ? 0 : 1); };
    std::vector<double> observed(2 * kN * kN, 0), expected(2 * kN * kN, 0);
    for (int i = 0; i < kN; ++i)
      for (int j = 0; i + j < kN; ++j) {
        const auto corner = [&](int bi, int bj) { return t.at(double(bi) / kN, double(bj) / kN); };
        expected[cell(i, j, true)] =
            SphericalTriangle(c.p, corner(i, j), corner(i + 1, j), corner(i, j + 1)).solidAngle();
        if (i + j + 2 <= kN)
          expected[cell(i, j, false)] =
              SphericalTriangle(c.p, corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1))
                  .solidAngle();
      }
    double total = 0;
    for (double e : expected)
      total += e;
    for (double& e : expected)
      e *= kSamples / total;

    shading::Pcg32 rng(3, 4);
    for (int s = 0; s < kSamples; ++s) {
      const float a = rng.nextFloat();
      const Vec3 w = spherical.sample({a, rng.nextFloat()});
      const auto [b1, b2] = barycentricAlong(t, c.p, w);
      const int i = std::clamp(static_cast<int>(b1 * kN), 0, kN - 1);
      const int j = std::clamp(static_cast<int>(b2 * kN), 0, kN - 1 - i);
      const bool up = (b1 * kN - i) + (b2 * kN - j) < 1 || i + j == kN - 1;
      observed[cell(i, j, up)] += 1;
    }
    const hairtest::ChiSquareResult r = hairtest::chiSquareTest(observed, expected);
    INFO(c.name << ": solid angle " << spherical.solidAngle() << " (cells sum to " << total << "); "
                << r.summary());
    // The grid's corners are rounded to float, which moves the outer edges by 1e-7 of the
    // triangle's size.
    CHECK(std::abs(total - spherical.solidAngle()) <= 1e-5 * total);
    CHECK(r.zeroCellSamples == 0);
    CHECK(r.pValue > alpha);
  }
}

TEST_CASE("SphericalTriangle: slivers seen from close by, down to the solid angle lights use",
          "[shading][sampling]") {
  // Where a vertex angle's sine nearly vanishes, the warp loses precision as the solid angle
  // shrinks: samples of a sliver seen from close by fall outside it by as much as its size (in
  // barycentric coordinates) from 1e-6 sr on (0.15 here, 1.3 in a larger stress test), 0.02 of
  // it from 1e-5. AreaLight samples by solid angle from 3e-4 sr on (AreaLight::kMinSolidAngle),
  // where they stay within 1e-3 of it (1.2e-5 here).
  constexpr double kMinSolidAngle = 3e-4;
  shading::Pcg32 rng(11, 12);
  int triangles = 0;
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const float width = std::pow(10.0f, -7 + 5 * rng.nextFloat());
    const float apex = 1.4f * rng.nextFloat() - 0.2f;
    const Triangle t{{0, 0, 0}, {1, 0, 0}, {apex, width, 0}};
    const float px = 2 * rng.nextFloat() - 0.5f, py = 0.2f * rng.nextFloat() - 0.1f;
    const Vec3 p{px, py, std::pow(10.0f, -4 + 4 * rng.nextFloat())};
    const SphericalTriangle spherical(p, t.v0, t.v1, t.v2);
    if (!(spherical.solidAngle() >= kMinSolidAngle)) continue;
    ++triangles;
    for (int k = 0; k < 20; ++k) {
      const float a = rng.nextFloat();
      const auto [b1, b2] = barycentricAlong(t, p, spherical.sample({a, rng.nextFloat()}));
      worst = std::max({worst, -b1, -b2, b1 + b2 - 1});
    }
  }
  INFO(triangles << " slivers; the farthest sample lies " << worst << " of the size outside");
  CHECK(triangles > 1000);
  CHECK(worst < 1e-3);
}
