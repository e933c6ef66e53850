// shading::Frame: orthonormal, right-handed frames; the fibre frame puts the viewer at azimuth 0.
#include <catch2/catch.hpp>
#include <cmath>

#include "shading/frame.h"
#include "shading/rng.h"

using shading::Frame;
using shading::Vec3;

namespace {

constexpr float kEps = 1e-5f;

Vec3 randomUnit(shading::Pcg32& rng) {
  const float z = 2 * rng.nextFloat() - 1, phi = shading::kTwoPi * rng.nextFloat();
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

void checkOrthonormal(const Frame& f) {
  CHECK(std::abs(length(f.x) - 1) < kEps);
  CHECK(std::abs(length(f.y) - 1) < kEps);
  CHECK(std::abs(length(f.z) - 1) < kEps);
  CHECK(std::abs(dot(f.x, f.y)) < kEps);
  CHECK(std::abs(dot(f.y, f.z)) < kEps);
  CHECK(std::abs(dot(f.z, f.x)) < kEps);
  const Vec3 c = cross(f.x, f.y);  // right-handed: x cross y = z
  CHECK(length(c - f.z) < kEps);
}

}  // namespace

TEST_CASE("Frame::fromX is orthonormal and right-handed", "[shading][frame]") {
  shading::Pcg32 rng(1, 1);
  std::vector<Vec3> axes{{1, 0, 0},      {-1, 0, 0},   {0, 1, 0},         {0, -1, 0},
                         {0, 0, 1},      {0, 0, -1},   {-0.0f, 0.0f, -1}, {0.0f, -0.0f, 1},
                         {1e-8f, 0, -1}, {0, 1e-8f, 1}};
  for (int i = 0; i < 2000; ++i)
    axes.push_back(randomUnit(rng));
  for (Vec3 axis : axes) {
    const Frame f = Frame::fromX(axis);
    INFO("axis (" << axis.x << ", " << axis.y << ", " << axis.z << ")");
    CHECK(f.x == axis);
    checkOrthonormal(f);
    // toLocal and fromLocal are inverse; the axis is local (1, 0, 0).
    const Vec3 v{0.3f, -0.5f, 0.8f};
    CHECK(length(f.toLocal(f.fromLocal(v)) - v) < kEps);
    CHECK(length(f.toLocal(axis) - Vec3{1, 0, 0}) < kEps);
  }
}

TEST_CASE("Frame::forFibre puts the viewer at azimuth 0", "[shading][frame]") {
  shading::Pcg32 rng(2, 2);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 tangent = randomUnit(rng), view = randomUnit(rng);
    if (std::abs(dot(tangent, view)) > 0.999f) continue;
    const Frame f = Frame::forFibre(tangent, view);
    checkOrthonormal(f);
    CHECK(f.x == tangent);
    const Vec3 local = f.toLocal(view);
    CHECK(std::abs(local.z) < kEps);  // azimuth atan2(z, y) = 0
    CHECK(local.y > 0);
    CHECK(std::abs(local.x - dot(view, tangent)) < kEps);  // sin(theta_o) preserved
  }
  // A view along the fibre: any normal direction serves, the frame stays valid.
  for (Vec3 t : {Vec3{0, 1, 0}, Vec3{0, 0, -1}, shading::normalize(Vec3{1, 2, 3})}) {
    checkOrthonormal(Frame::forFibre(t, t));
    checkOrthonormal(Frame::forFibre(t, -t));
  }
}
