// The pixel filters: construction and validation, shape (integral, symmetry, support) and the
// sample margin a bucket needs for them.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "reyes/pixel_filter.h"
#include "shading/rng.h"
#include "shading/vecmath.h"

using reyes::PixelFilter;

namespace {

PixelFilter filterNamed(const char* name, float xwidth, float ywidth) {
  std::string error;
  const std::optional<PixelFilter> f = PixelFilter::create(name, xwidth, ywidth, &error);
  INFO(error);
  REQUIRE(f);
  return *f;
}

// Midpoint rule over the filter box; exact enough for these piecewise-smooth profiles with an even
// number of cells (the kinks at 0 fall on cell boundaries).
double integral(const PixelFilter& f) {
  constexpr int n = 800;
  const double hx = f.xWidth() / n, hy = f.yWidth() / n;
  double sum = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      sum += f.evaluate(static_cast<float>(-f.radiusX() + (i + 0.5) * hx),
                        static_cast<float>(-f.radiusY() + (j + 0.5) * hy));
  return sum * hx * hy;
}

// The integral of each filter in closed form.
double expectedIntegral(PixelFilter::Kind kind, double w, double h) {
  switch (kind) {
    case PixelFilter::Kind::Box:
      return w * h;
    case PixelFilter::Kind::Triangle:
      return (w / 2) * (h / 2);
    case PixelFilter::Kind::Gaussian: {
      // Each axis: r * integral over [-1, 1] of exp(-2 u^2).
      const double axis = std::sqrt(shading::kPi / 2.0) * std::erf(std::sqrt(2.0));
      return (w / 2) * axis * (h / 2) * axis;
    }
    case PixelFilter::Kind::CatmullRom:
      // 2 pi times the integral of RISpec's radial profile times r over [0, 2], which is 7/30,
      // scaled from RISpec's width 4 to w x h.
      return 7 * shading::kPi / 15.0 * (w / 4) * (h / 4);
    case PixelFilter::Kind::Mitchell:
      // The Mitchell-Netravali cubic integrates to 1 over [-2, 2].
      return (w / 4) * (h / 4);
  }
  return 0;
}

}  // namespace

TEST_CASE("pixel filters are created by RenderMan name", "[filter]") {
  for (const char* name : {"box", "triangle", "gaussian", "catmull-rom", "mitchell"}) {
    const PixelFilter f = filterNamed(name, 3, 2.5f);
    CHECK(f.name() == name);
    CHECK(f.xWidth() == 3);
    CHECK(f.yWidth() == 2.5f);
  }
  const PixelFilter byDefault;
  CHECK(byDefault.kind() == PixelFilter::Kind::Gaussian);
  CHECK(byDefault.xWidth() == 2);
  CHECK(byDefault.yWidth() == 2);
}

TEST_CASE("pixel filters reject unknown names and bad widths", "[filter]") {
  std::string error;
  CHECK_FALSE(PixelFilter::create("sinc", 4, 4, &error));
  CHECK(error.find("sinc") != std::string::npos);
  CHECK_FALSE(PixelFilter::create("Gaussian", 2, 2));  // names are case-sensitive, as in RIB

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const float bad : {0.0f, -1.0f, nan, inf, -inf, 1000.0f, PixelFilter::kMaxWidth * 1.01f}) {
    INFO(bad);
    error.clear();
    CHECK_FALSE(PixelFilter::create("box", bad, 1, &error));
    CHECK_FALSE(error.empty());
    CHECK_FALSE(PixelFilter::create("box", 1, bad, &error));
  }
  CHECK(PixelFilter::create("box", PixelFilter::kMaxWidth, 0.01f));
}

TEST_CASE("pixel filters integrate to their closed-form shape", "[filter]") {
  const auto [name, w, h] = GENERATE(table<const char*, float, float>({
      {"box", 1, 1},
      {"box", 2.5f, 1.5f},
      {"triangle", 2, 2},
      {"triangle", 3, 1.5f},
      {"gaussian", 2, 2},
      {"gaussian", 3, 2},
      {"catmull-rom", 4, 4},
      {"catmull-rom", 3, 5},
      {"mitchell", 4, 4},
      {"mitchell", 2, 3},
  }));
  INFO(name << " " << w << " x " << h);
  const PixelFilter f = filterNamed(name, w, h);
  CHECK(integral(f) == Approx(expectedIntegral(f.kind(), w, h)).epsilon(2e-4));
}

TEST_CASE("pixel filters are symmetric, peak at the centre and vanish outside their box",
          "[filter]") {
  const char* name = GENERATE("box", "triangle", "gaussian", "catmull-rom", "mitchell");
  const PixelFilter f = filterNamed(name, 3, 2);
  INFO(name);
  shading::Pcg32 rng(7, 11);
  const float peak = f.evaluate(0, 0);
  CHECK(peak > 0);
  for (int i = 0; i < 2000; ++i) {
    const float x = (rng.nextFloat() * 2 - 1) * 2.5f, y = (rng.nextFloat() * 2 - 1) * 1.8f;
    const float v = f.evaluate(x, y);
    REQUIRE(v == f.evaluate(-x, y));
    REQUIRE(v == f.evaluate(x, -y));
    REQUIRE(v == f.evaluate(-x, -y));
    REQUIRE(v <= peak);
    if (std::abs(x) > f.radiusX() || std::abs(y) > f.radiusY()) REQUIRE(v == 0);
  }
  CHECK(f.evaluate(1.5001f, 0) == 0);
  CHECK(f.evaluate(0, 1.0001f) == 0);
  CHECK(f.evaluate(100, 100) == 0);
}

TEST_CASE("the filter box is half-open and sets the bucket's sample margin", "[filter]") {
  const PixelFilter box = filterNamed("box", 1, 1);
  CHECK(box.inSupport(-0.5f, -0.5f));
  CHECK_FALSE(box.inSupport(0.5f, 0));
  CHECK_FALSE(box.inSupport(0, 0.5f));
  CHECK(box.marginX() == 0);

  CHECK(filterNamed("gaussian", 2, 2).marginX() == 1);
  CHECK(filterNamed("gaussian", 3, 3).marginX() == 1);
  CHECK(filterNamed("catmull-rom", 4, 3.5f).marginX() == 2);
  CHECK(filterNamed("catmull-rom", 4, 3.5f).marginY() == 2);
  CHECK(filterNamed("box", 0.5f, 5.01f).marginX() == 0);
  CHECK(filterNamed("box", 0.5f, 5.01f).marginY() == 3);
}
