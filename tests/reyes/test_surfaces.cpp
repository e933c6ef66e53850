// Surface primitives: Sphere, Disk, Polygon, PointsPolygons and SubdivisionMesh, and the dicing
// they share (reyes/parametric_surface.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#include <catch2/catch.hpp>

#include "reyes/parametric_surface.h"
#include "reyes/polygons.h"
#include "reyes/quadrics.h"
#include "reyes/subdivision.h"

namespace {

using reyes::Attributes;
using reyes::Bound3;
using reyes::Camera;
using reyes::DiceContext;
using reyes::PolygonVariables;
using reyes::Primitive;
using reyes::PrimvarClass;
using reyes::PrimvarInput;
using reyes::ShadingGrid;
using reyes::SurfaceBuild;
using reyes::SurfacePatch;
using shading::Color;
using shading::Matrix4;
using shading::Vec3;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Camera perspectiveCamera(float fovDegrees = 40) {
  Camera c;
  c.xResolution = 640;
  c.yResolution = 480;
  c.projection = reyes::ProjectionType::Perspective;
  c.fovDegrees = fovDegrees;
  c.screenWindow = Camera::defaultScreenWindow(640, 480, 1);
  c.update();
  return c;
}

std::shared_ptr<const Attributes> attributes(float shadingRate = 1, bool reverse = false) {
  auto a = std::make_shared<Attributes>();
  a->shadingRate = shadingRate;
  a->reverseOrientation = reverse;
  a->color = {0.2f, 0.4f, 0.6f};
  a->opacity = {1, 0.5f, 1};
  return a;
}

bool contains(const Bound3& b, Vec3 p) {
  const Vec3 size = b.hi - b.lo;
  const float eps = 1e-5f * std::max({size.x, size.y, size.z, 1e-3f});
  return p.x >= b.lo.x - eps && p.x <= b.hi.x + eps && p.y >= b.lo.y - eps && p.y <= b.hi.y + eps &&
         p.z >= b.lo.z - eps && p.z <= b.hi.z + eps;
}

// The REYES loop without a hider: split until diceable, then dice. Checks on the way that each
// piece's grid respects the grid size and lies within the piece's bound.
std::vector<std::unique_ptr<ShadingGrid>> diceAll(std::vector<std::unique_ptr<Primitive>> todo,
                                                  const DiceContext& ctx) {
  std::vector<std::unique_ptr<ShadingGrid>> grids;
  int steps = 0;
  while (!todo.empty()) {
    REQUIRE(++steps < 1000000);
    std::unique_ptr<Primitive> prim = std::move(todo.back());
    todo.pop_back();
    if (!prim->diceable(ctx)) {
      prim->split(todo);
      continue;
    }
    std::unique_ptr<ShadingGrid> grid = prim->dice(ctx);
    REQUIRE(grid->kind == reyes::GridKind::Surface);
    REQUIRE(grid->micropolygonCount() <= static_cast<size_t>(ctx.gridSize));
    REQUIRE(grid->pointCount() == static_cast<size_t>(grid->nu + 1) * (grid->nv + 1));
    REQUIRE(grid->key == prim->key());
    const Bound3 bound = prim->bound();
    for (Vec3 p : grid->P)
      REQUIRE(contains(bound, p));
    grids.push_back(std::move(grid));
  }
  return grids;
}

std::vector<std::unique_ptr<ShadingGrid>> diceAll(SurfaceBuild build, const DiceContext& ctx) {
  REQUIRE(build.ok());
  return diceAll(std::move(build.primitives), ctx);
}

// Calls f(grid, i, j, index) for every vertex of every grid.
template <typename F>
void forEachVertex(const std::vector<std::unique_ptr<ShadingGrid>>& grids, F f) {
  for (const auto& g : grids)
    for (int j = 0; j <= g->nv; ++j)
      for (int i = 0; i <= g->nu; ++i)
        f(*g, i, j, static_cast<size_t>(j) * (g->nu + 1) + i);
}

// The normal of the grid's own facets at an interior vertex: central differences along u and v.
Vec3 facetNormal(const ShadingGrid& g, int i, int j) {
  const auto at = [&](int a, int b) { return g.P[static_cast<size_t>(b) * (g.nu + 1) + a]; };
  return normalize(cross(at(i + 1, j) - at(i - 1, j), at(i, j + 1) - at(i, j - 1)));
}

// Every shading normal is a unit vector agreeing with the facets of its grid, whose u x v order
// gives the front side (or the back with ReverseOrientation).
void checkNormalsFollowFacets(const std::vector<std::unique_ptr<ShadingGrid>>& grids,
                              bool reversed) {
  forEachVertex(grids, [&](const ShadingGrid& g, int i, int j, size_t k) {
    REQUIRE(length(g.N[k]) == Approx(1).epsilon(1e-5));
    if (i == 0 || j == 0 || i == g.nu || j == g.nv) return;
    const Vec3 facets = facetNormal(g, i, j);
    if (!shading::isFinite(facets)) return;  // a collapsed row: nothing to compare with
    REQUIRE(dot(g.N[k], facets) * (reversed ? -1 : 1) > 0.98f);
  });
}

float rasterArea(const Camera& camera, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const Vec3 p[4] = {camera.cameraToRaster(a), camera.cameraToRaster(b), camera.cameraToRaster(c),
                     camera.cameraToRaster(d)};
  float twice = 0;
  for (int k = 0; k < 4; ++k)
    twice += p[k].x * p[(k + 1) % 4].y - p[(k + 1) % 4].x * p[k].y;
  return 0.5f * std::abs(twice);
}

// Calls f(p00, p10, p11, p01) for every micropolygon.
template <typename F>
void forEachMicropolygon(const std::vector<std::unique_ptr<ShadingGrid>>& grids, F f) {
  for (const auto& g : grids)
    for (int j = 0; j < g->nv; ++j)
      for (int i = 0; i < g->nu; ++i) {
        const size_t k = static_cast<size_t>(j) * (g->nu + 1) + i;
        f(g->P[k], g->P[k + 1], g->P[k + g->nu + 2], g->P[k + g->nu + 1]);
      }
}

double cameraArea(const std::vector<std::unique_ptr<ShadingGrid>>& grids) {
  double area = 0;
  forEachMicropolygon(grids, [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    area += 0.5 * length(cross(b - a, c - a)) + 0.5 * length(cross(c - a, d - a));
  });
  return area;
}

bool hasWarningContaining(const SurfaceBuild& build, const std::string& text) {
  return std::any_of(
      build.warnings.begin(), build.warnings.end(),
      [&](const reyes::PrimitiveMessage& w) { return w.text.find(text) != std::string::npos; });
}

std::vector<float> flatten(const std::vector<Vec3>& points) {
  std::vector<float> values;
  for (Vec3 p : points)
    values.insert(values.end(), {p.x, p.y, p.z});
  return values;
}

// ---------------------------------------------------------------------------------------------
// Quadrics

TEST_CASE("Sphere: grid points lie on the sphere in camera space", "[surfaces][sphere]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const Vec3 centre{0.5f, -0.3f, 8};
  const Matrix4 m = Matrix4::rotate(30, {1, 1, 0}) * Matrix4::translate(centre);
  SurfaceBuild build = reyes::makeSphere(2, -2, 2, 360, m, attributes(), 7);
  REQUIRE(build.ok());
  REQUIRE(build.warnings.empty());
  REQUIRE(build.primitives.size() == 1);
  REQUIRE(build.primitives[0]->key() == 7);
  const auto grids = diceAll(std::move(build), ctx);
  REQUIRE(grids.size() > 1);
  forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
    REQUIRE(length(g.P[k] - centre) == Approx(2).epsilon(1e-5));
    REQUIRE(g.Cs[k] == Color(0.2f, 0.4f, 0.6f));
    REQUIRE(g.Os[k] == Color(1, 0.5f, 1));
  });
}

TEST_CASE("Sphere: normals point outward, inward when orientation is reversed, not by mirrors",
          "[surfaces][sphere]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const Vec3 centre{0, 0, 8};
  const Matrix4 place = Matrix4::rotate(-50, {0, 1, 1}) * Matrix4::translate(centre);
  const Matrix4 mirror = Matrix4::scale({1, 1, -1});
  struct Case {
    const char* name;
    bool reverse, mirrored, outward;
  };
  for (const Case c :
       {Case{"plain", false, false, true}, Case{"ReverseOrientation", true, false, false},
        Case{"mirroring transform", false, true, true}, Case{"both", true, true, false}}) {
    INFO(c.name);
    const Matrix4 m = c.mirrored ? mirror * place : place;
    const auto grids =
        diceAll(reyes::makeSphere(1.5f, -1.5f, 1.5f, 360, m, attributes(1, c.reverse), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 radial = normalize(g.P[k] - centre);
      REQUIRE(dot(g.N[k], radial) * (c.outward ? 1 : -1) > 0.999f);
    });
    // The parametrisation's facets turn with the mirror; the orientation turns with them.
    checkNormalsFollowFacets(grids, c.reverse != c.mirrored);
  }
}

TEST_CASE("Sphere: zmin, zmax and thetamax bound the surface", "[surfaces][sphere]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const Vec3 centre{0, 0, 5};
  for (const float thetamax : {120.f, -120.f, 300.f}) {
    INFO("thetamax " << thetamax);
    const float zmin = -0.5f, zmax = 0.8f;
    const auto grids = diceAll(
        reyes::makeSphere(1, zmin, zmax, thetamax, Matrix4::translate(centre), attributes(), 1),
        ctx);
    float lowest = 1e9f, highest = -1e9f, phiLo = 1e9f, phiHi = -1e9f;
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 p = g.P[k] - centre;
      REQUIRE(length(p) == Approx(1).epsilon(1e-5));
      lowest = std::min(lowest, p.z), highest = std::max(highest, p.z);
      // Angles in the sweep's own direction, from 0 to |thetamax|.
      float phi = shading::degrees(std::atan2(thetamax > 0 ? p.y : -p.y, p.x));
      if (phi < -1e-3f) phi += 360;
      if (std::abs(p.x) + std::abs(p.y) > 1e-4f) {
        phiLo = std::min(phiLo, phi), phiHi = std::max(phiHi, phi);
      }
    });
    REQUIRE(lowest == Approx(zmin).margin(1e-5));
    REQUIRE(highest == Approx(zmax).margin(1e-5));
    REQUIRE(phiLo == Approx(0).margin(1e-3));
    REQUIRE(phiHi == Approx(std::abs(thetamax)).margin(1e-3));
  }
}

TEST_CASE("Sphere: clamping and empty spheres", "[surfaces][sphere]") {
  const Matrix4 m = Matrix4::translate({0, 0, 5});
  SurfaceBuild clamped = reyes::makeSphere(1, -3, 3, 720, m, attributes(), 1);
  REQUIRE(clamped.ok());
  REQUIRE(clamped.primitives.size() == 1);
  REQUIRE(hasWarningContaining(clamped, "thetamax"));
  CHECK(reyes::makeSphere(0, -1, 1, 360, m, attributes(), 1).primitives.empty());
  CHECK(reyes::makeSphere(1, 0.5f, 0.5f, 360, m, attributes(), 1).primitives.empty());
  CHECK(reyes::makeSphere(1, -1, 1, 0, m, attributes(), 1).primitives.empty());
  CHECK(reyes::makeSphere(1, 2, 3, 360, m, attributes(), 1).primitives.empty());
  CHECK_FALSE(reyes::makeSphere(kNaN, -1, 1, 360, m, attributes(), 1).ok());
  CHECK_FALSE(reyes::makeSphere(1, -1, 1, kNaN, m, attributes(), 1).ok());
  Matrix4 bad = m;
  bad(0, 0) = kNaN;
  CHECK_FALSE(reyes::makeSphere(1, -1, 1, 360, bad, attributes(), 1).ok());
}

TEST_CASE("Sphere: a negative radius mirrors the sweep through the z axis", "[surfaces][sphere]") {
  // RISpec's formulas taken literally: P = r (cos theta cos phi, ...) with the latitudes from
  // asin(z / r). The points turn by 180 degrees about z; v runs the other way, so the front is
  // still outside.
  const Camera camera = perspectiveCamera();
  const Vec3 centre{0, 0, 6};
  const auto grids =
      diceAll(reyes::makeSphere(-1, -1, 0.5f, 90, Matrix4::translate(centre), attributes(), 1),
              DiceContext{camera, 256});
  forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
    const Vec3 p = g.P[k] - centre;
    REQUIRE(length(p) == Approx(1).epsilon(1e-5));
    REQUIRE(p.z <= 0.5f + 1e-5f);
    REQUIRE(p.x <= 1e-5f);
    REQUIRE(p.y <= 1e-5f);
    REQUIRE(dot(g.N[k], normalize(p)) > 0.999f);
  });
}

TEST_CASE("Quadrics: Cs and Os primitive variables", "[surfaces][disk][sphere]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const Vec3 offset{0, 0, 6};
  reyes::QuadricVariables v;

  SECTION("varying Cs interpolates over (u, v), uniform Os applies everywhere") {
    // A half disk: u = phi / 180 degrees, v = 1 - rho / radius, so no grid point is on a seam.
    const std::vector<float> cs{1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    const std::vector<float> os{0.25f, 0.5f, 0.75f};
    v.Cs = PrimvarInput{PrimvarClass::Varying, cs};
    v.Os = PrimvarInput{PrimvarClass::Uniform, os};
    SurfaceBuild build = reyes::makeDisk(0, 1, 180, Matrix4::translate(offset), attributes(), 1, v);
    REQUIRE(build.ok());
    REQUIRE(build.warnings.empty());
    const auto grids = diceAll(std::move(build.primitives), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 p = g.P[k] - offset;
      const float rho = std::hypot(p.x, p.y);
      const float u = rho > 1e-4f ? std::atan2(std::max(p.y, 0.f), p.x) / shading::kPi : 0.f;
      const float t = 1 - rho;
      const Color expected = Color(1, 0, 0) * ((1 - u) * (1 - t)) + Color(0, 1, 0) * (u * (1 - t)) +
                             Color(0, 0, 1) * ((1 - u) * t) + Color(1, 1, 1) * (u * t);
      if (rho > 1e-4f) {  // at the centre u is anything
        REQUIRE(g.Cs[k].r == Approx(expected.r).margin(1e-4));
        REQUIRE(g.Cs[k].g == Approx(expected.g).margin(1e-4));
      }
      REQUIRE(g.Cs[k].b == Approx(expected.b).margin(1e-4));
      REQUIRE(g.Os[k] == Color(0.25f, 0.5f, 0.75f));
    });
  }

  SECTION("constant Cs replaces the attributes' colour; Os stays the attributes'") {
    const std::vector<float> cs{0.9f, 0.8f, 0.7f};
    v.Cs = PrimvarInput{PrimvarClass::Constant, cs};
    const auto grids = diceAll(
        reyes::makeSphere(1, -1, 1, 360, Matrix4::translate(offset), attributes(), 1, v), ctx);
    REQUIRE_FALSE(grids.empty());
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(g.Cs[k] == Color(0.9f, 0.8f, 0.7f));
      REQUIRE(g.Os[k] == Color(1, 0.5f, 1));
    });
  }

  SECTION("counts are those of RISpec's quadrics: 1 constant or uniform, 4 otherwise") {
    const std::vector<float> two{1, 0, 0, 0, 1, 0};
    v.Os = PrimvarInput{PrimvarClass::Vertex, two};
    const SurfaceBuild shortOs = reyes::makeSphere(1, -1, 1, 360, Matrix4(), attributes(), 1, v);
    REQUIRE_FALSE(shortOs.ok());
    CHECK(shortOs.error.text == "\"Os\" (vertex) needs 12 values, has 6");
    CHECK(shortOs.error.parameter == "Os");
    v.Os.reset();
    v.Cs = PrimvarInput{PrimvarClass::Uniform, two};
    const SurfaceBuild extra = reyes::makeDisk(0, 1, 360, Matrix4(), attributes(), 1, v);
    REQUIRE(extra.ok());
    CHECK(hasWarningContaining(extra, "\"Cs\" (uniform) has 6 values; 3 are used"));
    const std::vector<float> infinite{1, std::numeric_limits<float>::infinity(), 0};
    v.Cs = PrimvarInput{PrimvarClass::Constant, infinite};
    CHECK_FALSE(reyes::makeDisk(0, 1, 360, Matrix4(), attributes(), 1, v).ok());
  }
}

TEST_CASE("Disk: height, radius and thetamax", "[surfaces][disk]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const Vec3 offset{0.3f, 0.2f, 6};
  for (const bool reverse : {false, true}) {
    const auto grids = diceAll(
        reyes::makeDisk(0.5f, 2, 270, Matrix4::translate(offset), attributes(1, reverse), 3), ctx);
    float rhoMax = 0, phiMax = 0;
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 p = g.P[k] - offset;
      REQUIRE(p.z == Approx(0.5f).margin(1e-5));
      const float rho = std::hypot(p.x, p.y);
      REQUIRE(rho <= 2 + 1e-5f);
      rhoMax = std::max(rhoMax, rho);
      if (rho > 1e-4f) {
        float phi = shading::degrees(std::atan2(p.y, p.x));
        if (phi < -1e-3f) phi += 360;
        REQUIRE(phi <= 270 + 1e-3f);
        phiMax = std::max(phiMax, phi);
      }
      // The front faces +z: u (phi) x v (toward the centre) = +z.
      REQUIRE(g.N[k].z == Approx(reverse ? -1 : 1).margin(1e-6));
    });
    REQUIRE(rhoMax == Approx(2).margin(1e-5));
    REQUIRE(phiMax == Approx(270).margin(1e-3));
    checkNormalsFollowFacets(grids, reverse);
  }
  CHECK(reyes::makeDisk(1, 0, 360, Matrix4(), attributes(), 1).primitives.empty());
  CHECK_FALSE(reyes::makeDisk(kNaN, 1, 360, Matrix4(), attributes(), 1).ok());
}

// ---------------------------------------------------------------------------------------------
// Dicing at the shading rate

TEST_CASE("Micropolygons are about the shading rate in raster area", "[surfaces][dicing]") {
  const Camera camera = perspectiveCamera();
  const float rate = 4;
  const DiceContext ctx{camera, 256};

  SECTION("a quad facing the camera") {
    // Screen-parallel and planar, so projection is affine on it and every micropolygon edge is
    // at most sqrt(rate): no area exceeds the rate. ceil() rounds each grid's edge down by at
    // most a factor (n - 1) / n with n >= 4 here, so the mean is above (3/4)^2 of it.
    PolygonVariables v;
    const std::vector<float> P = flatten({{-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}});
    v.P = P;
    const auto grids = diceAll(reyes::makePolygon(v, Matrix4(), attributes(rate), 1), ctx);
    double sum = 0, maxArea = 0;
    size_t count = 0;
    forEachMicropolygon(grids, [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
      const double area = rasterArea(camera, a, b, c, d);
      sum += area, maxArea = std::max(maxArea, area), ++count;
    });
    REQUIRE(maxArea <= rate * 1.001);
    REQUIRE(sum / count >= rate * 0.5625);
  }

  SECTION("a sphere") {
    // The estimate bounds each grid's mean edge by sqrt(rate), so the mean area stays below
    // the rate (foreshortening at the silhouette pulls it lower). Dicing is uniform in the
    // parameters, so single edges run longer than their grid's mean where the projection
    // stretches the surface most: some micropolygons exceed the rate, none by a factor 2.
    const auto grids = diceAll(
        reyes::makeSphere(2, -2, 2, 360, Matrix4::translate({0, 0, 8}), attributes(rate), 1), ctx);
    double sum = 0, maxArea = 0;
    size_t count = 0;
    forEachMicropolygon(grids, [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
      const double area = rasterArea(camera, a, b, c, d);
      sum += area, maxArea = std::max(maxArea, area), ++count;
    });
    const double mean = sum / count;
    INFO("mean " << mean << " max " << maxArea);
    REQUIRE(maxArea <= rate * 2);
    REQUIRE(mean >= rate * 0.3);
    REQUIRE(mean <= rate);
  }
}

TEST_CASE("Grids respect the grid size after splitting", "[surfaces][dicing]") {
  const Camera camera = perspectiveCamera();
  for (const int gridSize : {4, 64, 256}) {
    INFO("gridsize " << gridSize);
    const DiceContext ctx{camera, gridSize};
    // diceAll checks every grid against ctx.gridSize.
    diceAll(reyes::makeSphere(1, -1, 1, 360, Matrix4::translate({0, 0, 4}), attributes(16), 1),
            ctx);
    PolygonVariables v;
    const std::vector<float> P = flatten({{-3, -1, 9}, {3, -1, 9}, {3, 1, 12}, {-3, 1, 12}});
    v.P = P;
    const auto quad = diceAll(reyes::makePolygon(v, Matrix4(), attributes(4), 1), ctx);
    size_t micropolygons = 0;
    double area = 0;
    forEachMicropolygon(quad, [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
      area += rasterArea(camera, a, b, c, d);
      ++micropolygons;
    });
    // No micropolygon of this flat quad is larger than the rate on average; ceil() adds at
    // most one row and one column to each grid, a factor (1 + 1/n)^2 for n per side: about 2
    // for the 2 x 2 grids of gridsize 4, well under 1.5 for grids of 8 x 8 and more.
    const double rates = area / 4;
    INFO("micropolygons " << micropolygons << " for " << rates << " shading rates");
    REQUIRE(micropolygons >= rates);
    REQUIRE(micropolygons <= rates * (gridSize == 4 ? 2.25 : 1.5));
    REQUIRE(quad.size() * gridSize >= micropolygons);
  }
}

TEST_CASE("Keys of pieces are distinct and deterministic", "[surfaces][dicing]") {
  SurfaceBuild build =
      reyes::makeSphere(1, -1, 1, 360, Matrix4::translate({0, 0, 4}), attributes(), 42);
  std::vector<std::unique_ptr<Primitive>> pieces;
  build.primitives[0]->split(pieces);
  REQUIRE(pieces.size() == 2);
  REQUIRE(pieces[0]->key() != pieces[1]->key());
  REQUIRE(pieces[0]->key() == Primitive::childKey(42, 0));
  REQUIRE(pieces[1]->key() == Primitive::childKey(42, 1));
  // The longer side of a full sphere is around it: u.
  const auto* first = dynamic_cast<const SurfacePatch*>(pieces[0].get());
  REQUIRE(first);
  REQUIRE(first->range().u1 == 0.5f);
  REQUIRE(first->range().v1 == 1);
}

// ---------------------------------------------------------------------------------------------
// Polygons

TEST_CASE("Polygon: a planar quad's diced area is its area", "[surfaces][polygon]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 64};
  const Matrix4 m = Matrix4::rotate(35, {1, -2, 0.5f}) * Matrix4::translate({0, 0, 7});
  struct Shape {
    const char* name;
    std::vector<Vec3> points;
    double area;
  };
  const float r = 1.5f;
  std::vector<Vec3> pentagon, hexagon;
  for (int k = 0; k < 5; ++k)
    pentagon.push_back(
        {r * std::cos(k * shading::kTwoPi / 5), r * std::sin(k * shading::kTwoPi / 5), 0});
  for (int k = 0; k < 6; ++k)
    hexagon.push_back(
        {r * std::cos(k * shading::kTwoPi / 6), r * std::sin(k * shading::kTwoPi / 6), 0});
  const std::vector<Shape> shapes{
      {"trapezoid", {{-2, -1, 0}, {2, -1, 0}, {1, 1, 0}, {-0.5f, 1, 0}}, (4 + 1.5) / 2 * 2},
      {"triangle", {{-1, -1, 0}, {2, -1, 0}, {0, 1.5f, 0}}, 0.5 * 3 * 2.5},
      {"pentagon", pentagon, 2.5 * r * r * std::sin(shading::kTwoPi / 5)},
      {"hexagon", hexagon, 3 * std::sqrt(3.0) / 2 * r * r},
  };
  for (const Shape& s : shapes)
    for (const Matrix4& place : {m, Matrix4::scale({1, 1, -1}) * m}) {
      INFO(s.name << (place == m ? "" : ", mirrored"));
      PolygonVariables v;
      const std::vector<float> P = flatten(s.points);
      v.P = P;
      SurfaceBuild build = reyes::makePolygon(v, place, attributes(), 1);
      REQUIRE(build.ok());
      REQUIRE(build.primitives.size() == (s.points.size() <= 4 ? 1 : s.points.size()));
      const auto grids = diceAll(std::move(build), ctx);
      REQUIRE(cameraArea(grids) == Approx(s.area).epsilon(1e-4));
      // Counter-clockwise in object space (x, y): the front faces object +z, mirrored or not
      // (an orthogonal map carries normals as it carries vectors).
      const Vec3 front = normalize(place.transformVector({0, 0, 1}));
      forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
        REQUIRE(dot(g.N[k], front) == Approx(1).margin(1e-4));
      });
    }
}

TEST_CASE("Polygon: primitive variables", "[surfaces][polygon]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  const std::vector<float> P = flatten({{-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}});
  PolygonVariables v;
  v.P = P;

  SECTION("vertex Cs interpolates bilinearly and constant Os applies everywhere") {
    const std::vector<float> cs{1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    const std::vector<float> os{0.5f, 0.5f, 0.5f};
    v.Cs = PrimvarInput{PrimvarClass::Vertex, cs};
    v.Os = PrimvarInput{PrimvarClass::Constant, os};
    const auto grids = diceAll(reyes::makePolygon(v, Matrix4(), attributes(), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const float u = (g.P[k].x + 1) / 2, t = (g.P[k].y + 1) / 2;
      const Color expected = Color(1, 0, 0) * ((1 - u) * (1 - t)) + Color(0, 1, 0) * (u * (1 - t)) +
                             Color(0, 0, 1) * (u * t) + Color(1, 1, 1) * ((1 - u) * t);
      REQUIRE(g.Cs[k].r == Approx(expected.r).margin(1e-5));
      REQUIRE(g.Cs[k].g == Approx(expected.g).margin(1e-5));
      REQUIRE(g.Cs[k].b == Approx(expected.b).margin(1e-5));
      REQUIRE(g.Os[k] == Color(0.5f));
    });
  }

  SECTION("N is a shading normal, turned to the front side") {
    // The vertex order is counter-clockwise seen from the camera, so the front faces +z, away.
    const Vec3 tilted = normalize(Vec3{0.3f, 0, -1});
    const std::vector<float> n = flatten({tilted});
    v.N = PrimvarInput{PrimvarClass::Constant, n};
    const auto grids = diceAll(reyes::makePolygon(v, Matrix4(), attributes(), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(g.N[k].x == Approx(-tilted.x).margin(1e-5));
      REQUIRE(g.N[k].z == Approx(-tilted.z).margin(1e-5));
    });
  }

  SECTION("N keeps the user's direction under a mirror") {
    // Mirrored in x, the vertex order turns clockwise seen from the camera, and the front
    // still faces +z with N.
    const std::vector<float> n = flatten({{1, 0, 1}});
    v.N = PrimvarInput{PrimvarClass::Constant, n};
    const auto grids =
        diceAll(reyes::makePolygon(v, Matrix4::scale({-1, 1, 1}), attributes(), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 expected = normalize(Vec3{-1, 0, 1});
      REQUIRE(g.N[k].x == Approx(expected.x).margin(1e-5));
      REQUIRE(g.N[k].z == Approx(expected.z).margin(1e-5));
    });
  }

  SECTION("N transforms as a normal") {
    const std::vector<float> n = flatten({{1, 0, 1}});
    v.N = PrimvarInput{PrimvarClass::Uniform, n};
    // Stretching x by 2 halves the normal's x.
    const Matrix4 m = Matrix4::scale({2, 1, 1});
    const auto grids = diceAll(reyes::makePolygon(v, m, attributes(), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      const Vec3 expected = normalize(Vec3{0.5f, 0, 1});
      REQUIRE(g.N[k].x == Approx(expected.x).margin(1e-5));
      REQUIRE(g.N[k].z == Approx(expected.z).margin(1e-5));
    });
  }
}

TEST_CASE("Polygon: invalid input is rejected with a message", "[surfaces][polygon]") {
  const std::vector<float> quad = flatten({{0, 0, 5}, {1, 0, 5}, {1, 1, 5}, {0, 1, 5}});
  const auto make = [](const PolygonVariables& v, const Matrix4& m = Matrix4()) {
    return reyes::makePolygon(v, m, attributes(), 1);
  };
  const auto fails = [&](const PolygonVariables& v, const std::string& text) {
    const SurfaceBuild b = make(v);
    INFO(b.error.text);
    REQUIRE_FALSE(b.ok());
    REQUIRE(b.primitives.empty());
    REQUIRE(b.error.text.find(text) != std::string::npos);
  };
  PolygonVariables v;
  const std::vector<float> eight(quad.begin(), quad.begin() + 8);
  v.P = eight;
  fails(v, "whole number");
  const std::vector<float> two(quad.begin(), quad.begin() + 6);
  v.P = two;
  fails(v, "at least 3");
  std::vector<float> nan = quad;
  nan[4] = kNaN;
  v.P = nan;
  fails(v, "not finite");

  v.P = quad;
  const std::vector<float> shortCs{1, 0, 0, 0, 1, 0};
  v.Cs = PrimvarInput{PrimvarClass::Vertex, shortCs};
  fails(v, "\"Cs\" (vertex) needs 12 values, has 6");
  const std::vector<float> ragged{1, 0, 0, 0};
  v.Cs = PrimvarInput{PrimvarClass::Constant, ragged};
  fails(v, "whole number");
  const std::vector<float> badOs{1, kNaN, 0};
  v.Cs.reset();
  v.Os = PrimvarInput{PrimvarClass::Uniform, badOs};
  fails(v, "\"Os\" (uniform) has a value that is not finite");

  v.Os.reset();
  Matrix4 infinite;
  infinite(3, 2) = std::numeric_limits<float>::infinity();
  REQUIRE_FALSE(make(v, infinite).ok());

  // Too many values is a warning, as in RISpec.
  const std::vector<float> longCs{1, 0, 0, 0, 1, 0};
  v.Cs = PrimvarInput{PrimvarClass::Constant, longCs};
  const SurfaceBuild extra = make(v);
  REQUIRE(extra.ok());
  REQUIRE(extra.primitives.size() == 1);
  REQUIRE(hasWarningContaining(extra, "\"Cs\" (constant) has 6 values; 3 are used"));
}

TEST_CASE("Polygon: degenerate polygons dice without trouble", "[surfaces][polygon]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  for (const auto& points :
       {std::vector<Vec3>{{0, 0, 5}, {1, 0, 5}, {2, 0, 5}},
        std::vector<Vec3>{{0, 0, 5}, {0, 0, 5}, {0, 0, 5}, {0, 0, 5}},
        std::vector<Vec3>{{0, 0, 5}, {1, 0, 5}, {1, 0, 5}, {0, 1, 5}, {0, 1, 5}}}) {
    PolygonVariables v;
    const std::vector<float> P = flatten(points);
    v.P = P;
    const auto grids = diceAll(reyes::makePolygon(v, Matrix4(), attributes(), 1), ctx);
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(shading::isFinite(g.N[k]));
      REQUIRE(length(g.N[k]) == Approx(1).epsilon(1e-5));
    });
  }
}

TEST_CASE("PointsPolygons: faces share vertices", "[surfaces][polygon]") {
  const Camera camera = perspectiveCamera();
  const DiceContext ctx{camera, 256};
  // Two quads and a triangle around a shared edge 1-4 and vertex 2.
  const std::vector<float> P =
      flatten({{-1, -1, 6}, {0, -1, 6}, {1, -1, 6}, {-1, 1, 6}, {0, 1, 6}, {1, 1, 6}, {2, 0, 6}});
  const std::vector<int> nvertices{4, 4, 3};
  const std::vector<int> vertices{0, 1, 4, 3, 1, 2, 5, 4, 2, 6, 5};
  const std::vector<float> cs = flatten(
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}, {0.5f, 0.5f, 0.5f}});
  PolygonVariables v;
  v.P = P;
  v.Cs = PrimvarInput{PrimvarClass::Varying, cs};
  SurfaceBuild build =
      reyes::makePointsPolygons(nvertices, vertices, v, Matrix4(), attributes(), 9);
  REQUIRE(build.ok());
  REQUIRE(build.primitives.size() == 3);
  REQUIRE(build.primitives[0]->key() != build.primitives[1]->key());
  std::vector<std::unique_ptr<ShadingGrid>> grids;
  for (auto& prim : build.primitives)
    grids.push_back(prim->dice(ctx));
  REQUIRE(cameraArea(grids) == Approx(4 + 1).epsilon(1e-5));
  // Wherever a grid vertex lands on a mesh vertex it has that vertex's colour, whichever face
  // it belongs to.
  const std::vector<Vec3> points{{-1, -1, 6}, {0, -1, 6}, {1, -1, 6}, {-1, 1, 6},
                                 {0, 1, 6},   {1, 1, 6},  {2, 0, 6}};
  std::set<std::pair<const ShadingGrid*, size_t>> found;
  forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
    for (size_t p = 0; p < points.size(); ++p)
      if (length(g.P[k] - points[p]) < 1e-6f) {
        REQUIRE(g.Cs[k] == Color(cs[3 * p], cs[3 * p + 1], cs[3 * p + 2]));
        found.insert({&g, p});
      }
  });
  REQUIRE(found.size() == 4 + 4 + 3);

  SECTION("uniform and facevarying colours") {
    const std::vector<float> perFace = flatten({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
    v.Cs = PrimvarInput{PrimvarClass::Uniform, perFace};
    SurfaceBuild uniform =
        reyes::makePointsPolygons(nvertices, vertices, v, Matrix4(), attributes(), 9);
    for (int f = 0; f < 3; ++f) {
      const auto grid = uniform.primitives[f]->dice(ctx);
      for (Color c : grid->Cs)
        REQUIRE(c == Color(perFace[3 * f], perFace[3 * f + 1], perFace[3 * f + 2]));
    }
    std::vector<float> perCorner;
    for (int k = 0; k < 11; ++k)
      perCorner.insert(perCorner.end(), {k / 10.f, 0, 0});
    v.Cs = PrimvarInput{PrimvarClass::FaceVarying, perCorner};
    SurfaceBuild faceVarying =
        reyes::makePointsPolygons(nvertices, vertices, v, Matrix4(), attributes(), 9);
    REQUIRE(faceVarying.ok());
    // Face 1's first corner is corner 4 of the request, at vertex 1.
    const auto grid = faceVarying.primitives[1]->dice(ctx);
    REQUIRE(grid->P[0] == (Vec3{0, -1, 6}));
    REQUIRE(grid->Cs[0].r == Approx(0.4f));
  }
}

TEST_CASE("PointsPolygons: invalid topology is rejected", "[surfaces][polygon]") {
  const std::vector<float> P = flatten({{0, 0, 5}, {1, 0, 5}, {1, 1, 5}, {0, 1, 5}});
  PolygonVariables v;
  v.P = P;
  const auto error = [&](std::vector<int> nvertices, std::vector<int> vertices) {
    const SurfaceBuild b =
        reyes::makePointsPolygons(nvertices, vertices, v, Matrix4(), attributes(), 1);
    REQUIRE(b.primitives.empty());
    return b.error.text;
  };
  CHECK(error({3, 2}, {0, 1, 2, 2, 3}).find("face 1 has 2 vertices") != std::string::npos);
  CHECK(error({4}, {0, 1, 2}).find("add up to 4") != std::string::npos);
  CHECK(error({3}, {0, -1, 2}).find("negative") != std::string::npos);
  CHECK(error({3}, {0, 1, 7}).find("\"P\" (vertex) needs 24 values") != std::string::npos);
  CHECK(error({0}, {}).find("face 0 has 0 vertices") != std::string::npos);
  const std::vector<float> cs = flatten({{1, 0, 0}});
  v.Cs = PrimvarInput{PrimvarClass::Uniform, cs};
  CHECK(error({3, 3}, {0, 1, 2, 0, 2, 3}).find("\"Cs\" (uniform) needs 6") != std::string::npos);
  v.Cs.reset();
  // An unused point is only a warning; no faces at all is not an error.
  const SurfaceBuild spare = reyes::makePointsPolygons(
      std::vector<int>{3}, std::vector<int>{0, 1, 2}, v, Matrix4(), attributes(), 1);
  REQUIRE(spare.ok());
  REQUIRE(hasWarningContaining(spare, "\"P\" (vertex) has 12 values; 9 are used"));
  const SurfaceBuild none =
      reyes::makePointsPolygons({}, {}, PolygonVariables{}, Matrix4(), attributes(), 1);
  REQUIRE(none.ok());
  REQUIRE(none.primitives.empty());
}

// ---------------------------------------------------------------------------------------------
// Subdivision meshes

struct Mesh {
  std::vector<Vec3> points;
  std::vector<int> nvertices, vertices;
  reyes::rib::SubdivisionTags tags;
  bool opaque = false;  // attributes()'s opacity otherwise, which is not

  SurfaceBuild build(const Matrix4& m = Matrix4(), std::string_view scheme = "catmull-clark",
                     bool reverse = false) const {
    const std::vector<float> P = flatten(points);
    auto a = std::make_shared<Attributes>(*attributes(1, reverse));
    if (opaque) a->opacity = shading::Color(1);
    return reyes::makeSubdivisionMesh(scheme, nvertices, vertices, tags, P, m, std::move(a), 5);
  }
  void addTag(std::string name, std::vector<int> ints, std::vector<float> floats) {
    tags.names.push_back(std::move(name));
    tags.argCounts.push_back(static_cast<int>(ints.size()));
    tags.argCounts.push_back(static_cast<int>(floats.size()));
    tags.ints.insert(tags.ints.end(), ints.begin(), ints.end());
    tags.floats.insert(tags.floats.end(), floats.begin(), floats.end());
  }
};

// The cube [-1, 1]^3, every face counter-clockwise seen from outside.
Mesh cube() {
  Mesh m;
  m.points = {{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}, {1, 1, -1},
              {-1, -1, 1},  {1, -1, 1},  {-1, 1, 1},  {1, 1, 1}};
  m.nvertices = {4, 4, 4, 4, 4, 4};
  m.vertices = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  return m;
}

// A square pyramid: a quad base and four triangles, all counter-clockwise seen from outside.
Mesh pyramid() {
  Mesh m;
  m.points = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 1.5f}};
  m.nvertices = {4, 3, 3, 3, 3};
  m.vertices = {0, 3, 2, 1, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  return m;
}

// A pentagonal prism: two pentagons and five quads.
Mesh prism() {
  Mesh m;
  for (float z : {-1.f, 1.f})
    for (int k = 0; k < 5; ++k)
      m.points.push_back({std::cos(k * shading::kTwoPi / 5), std::sin(k * shading::kTwoPi / 5), z});
  m.nvertices = {5, 5, 4, 4, 4, 4, 4};
  m.vertices = {4, 3, 2, 1, 0, 5, 6, 7, 8, 9};
  for (int k = 0; k < 5; ++k)
    m.vertices.insert(m.vertices.end(), {k, (k + 1) % 5, 5 + (k + 1) % 5, 5 + k});
  return m;
}

Vec3 centroid(const std::vector<Vec3>& points) {
  Vec3 c;
  for (Vec3 p : points)
    c += p;
  return c / static_cast<float>(points.size());
}

TEST_CASE("SubdivisionMesh: a cube's limit surface is inside the cube and symmetric",
          "[surfaces][subdivision]") {
  const Camera camera = perspectiveCamera();
  const Vec3 offset{0, 0, 6};
  SurfaceBuild build = cube().build(Matrix4::translate(offset));
  REQUIRE(build.ok());
  REQUIRE(build.warnings.empty());
  REQUIRE(build.primitives.size() == 6);
  const auto grids = diceAll(std::move(build), DiceContext{camera, 64});
  Vec3 lo{1e9f, 1e9f, 1e9f}, hi{-1e9f, -1e9f, -1e9f};
  forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
    const Vec3 p = g.P[k] - offset;
    REQUIRE(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) < 0.99f);
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    REQUIRE(dot(g.N[k], normalize(p)) > 0.5f);
  });
  // The extremes are the face centres, the same for all six faces.
  for (float e : {-lo.x, -lo.y, -lo.z, hi.x, hi.y, hi.z})
    REQUIRE(e == Approx(hi.x).epsilon(1e-4));
  checkNormalsFollowFacets(grids, false);
}

TEST_CASE("SubdivisionMesh: limit points agree with PrimvarRefiner::Limit",
          "[surfaces][subdivision]") {
  namespace Far = OpenSubdiv::Far;
  struct Vertex {
    Vec3 p;
    void Clear(void* = nullptr) { p = {}; }
    void AddWithWeight(const Vertex& src, float w) { p += src.p * w; }
  };
  const Camera camera = perspectiveCamera();
  for (const Mesh& mesh : {cube(), pyramid(), prism()}) {
    // OpenSubdiv's own limit positions of the base vertices, after one uniform level (whose
    // first vertices are the children of the base vertices, in order).
    Far::TopologyDescriptor desc;
    desc.numVertices = static_cast<int>(mesh.points.size());
    desc.numFaces = static_cast<int>(mesh.nvertices.size());
    desc.numVertsPerFace = mesh.nvertices.data();
    desc.vertIndicesPerFace = mesh.vertices.data();
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc));
    Far::TopologyRefiner::UniformOptions options(1);
    options.fullTopologyInLastLevel = true;
    refiner->RefineUniform(options);
    std::vector<Vertex> level0(mesh.points.size()), level1(refiner->GetLevel(1).GetNumVertices());
    for (size_t i = 0; i < mesh.points.size(); ++i)
      level0[i].p = mesh.points[i];
    const Far::PrimvarRefiner primvar(*refiner);
    Vertex* coarse = level0.data();
    Vertex* fine = level1.data();
    primvar.Interpolate(1, coarse, fine);
    std::vector<Vertex> limit(level1.size());
    Vertex* limitPoints = limit.data();
    primvar.Limit(fine, limitPoints);

    const Vec3 offset{0.2f, -0.1f, 6};
    SurfaceBuild build = mesh.build(Matrix4::translate(offset));
    REQUIRE(build.ok());
    // Ptex faces in order: one per quad, one per corner of any other face. The grid corner at
    // (0, 0) is the face's vertex (of a quad: vertices 0-3 at (0,0), (1,0), (1,1), (0,1)).
    size_t ptex = 0, first = 0;
    for (int n : mesh.nvertices) {
      const auto compare = [&](const ShadingGrid& g, size_t gridIndex, int vertex) {
        const Vec3 expected = limit[vertex].p + offset;
        REQUIRE(length(g.P[gridIndex] - expected) < 1e-5f);
      };
      if (n == 4) {
        const auto g = build.primitives[ptex++]->dice(DiceContext{camera, 256});
        const size_t last = g->pointCount() - 1, row = static_cast<size_t>(g->nu) + 1;
        compare(*g, 0, mesh.vertices[first]);
        compare(*g, g->nu, mesh.vertices[first + 1]);
        compare(*g, last, mesh.vertices[first + 2]);
        compare(*g, last + 1 - row, mesh.vertices[first + 3]);
      } else {
        for (int k = 0; k < n; ++k) {
          const auto g = build.primitives[ptex++]->dice(DiceContext{camera, 256});
          compare(*g, 0, mesh.vertices[first + k]);
        }
      }
      first += n;
    }
    REQUIRE(ptex == build.primitives.size());
  }
}

TEST_CASE("SubdivisionMesh: faces that are not quads", "[surfaces][subdivision]") {
  const Camera camera = perspectiveCamera();
  for (const Mesh& mesh : {pyramid(), prism()}) {
    const Vec3 offset{0, 0, 7};
    SurfaceBuild build = mesh.build(Matrix4::rotate(20, {1, 0, 0}) * Matrix4::translate(offset));
    REQUIRE(build.ok());
    size_t ptexFaces = 0;
    for (int n : mesh.nvertices)
      ptexFaces += n == 4 ? 1 : n;
    REQUIRE(build.primitives.size() == ptexFaces);
    const auto grids = diceAll(std::move(build), DiceContext{camera, 64});
    // Convex meshes: the limit surface faces away from the control points' centroid.
    const Vec3 middle =
        Matrix4::rotate(20, {1, 0, 0}).transformPoint(centroid(mesh.points)) + offset;
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(shading::isFinite(g.P[k]));
      REQUIRE(dot(g.N[k], normalize(g.P[k] - middle)) > 0.2f);
    });
    checkNormalsFollowFacets(grids, false);
  }
}

TEST_CASE("SubdivisionMesh: orientation follows ReverseOrientation, not mirroring",
          "[surfaces][subdivision]") {
  const Camera camera = perspectiveCamera();
  const Vec3 offset{0, 0, 6};
  for (const bool reverse : {false, true})
    for (const bool mirrored : {false, true}) {
      const Matrix4 m =
          (mirrored ? Matrix4::scale({-1, 1, 1}) : Matrix4()) * Matrix4::translate(offset);
      const auto grids =
          diceAll(cube().build(m, "catmull-clark", reverse), DiceContext{camera, 256});
      const float outward = reverse ? -1 : 1;
      forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
        REQUIRE(dot(g.N[k], normalize(g.P[k] - offset)) * outward > 0.5f);
      });
    }
}

TEST_CASE("SubdivisionMesh: a flat grid subdivides to its plane", "[surfaces][subdivision]") {
  const Camera camera = perspectiveCamera();
  Mesh grid;
  constexpr int n = 4;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      grid.points.push_back({float(i), float(j), 0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int v = j * (n + 1) + i;
      grid.nvertices.push_back(4);
      grid.vertices.insert(grid.vertices.end(), {v, v + 1, v + n + 2, v + n + 1});
    }
  const Matrix4 m = Matrix4::translate({-2, -2, 6});

  SECTION("interpolating the boundary reaches the edges and corners") {
    grid.addTag("interpolateboundary", {}, {});
    SurfaceBuild build = grid.build(m);
    REQUIRE(build.ok());
    REQUIRE(build.primitives.size() == n * n);
    const auto grids = diceAll(std::move(build), DiceContext{camera, 256});
    float xLo = 1e9f, xHi = -1e9f;
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(g.P[k].z == Approx(6).margin(1e-5));
      REQUIRE(g.N[k].z == Approx(1).margin(1e-5));
      xLo = std::min(xLo, g.P[k].x), xHi = std::max(xHi, g.P[k].x);
    });
    REQUIRE(xLo == Approx(-2).margin(1e-5));
    REQUIRE(xHi == Approx(2).margin(1e-5));
    // Pieces of a split limit patch overlap by 1/64 of their size at interior seams (so that
    // T-junctions leave no cracks; tests/render checks the coverage), so the summed grid area
    // exceeds the plane's 16 by at most 4/64 per level of splitting, never falls short of it.
    const float area = cameraArea(grids);
    REQUIRE(area >= 16 * (1 - 1e-4f));
    REQUIRE(area <= 16 * (1 + 0.25f));
  }

  SECTION("without interpolateboundary the boundary faces are not drawn") {
    SurfaceBuild build = grid.build(m);
    REQUIRE(build.ok());
    REQUIRE(build.primitives.size() == (n - 2) * (n - 2));
    const auto grids = diceAll(std::move(build), DiceContext{camera, 256});
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(g.P[k].z == Approx(6).margin(1e-5));
    });
  }

  SECTION("a hole removes a face; creases and corners are accepted") {
    grid.addTag("interpolateboundary", {2}, {});
    grid.addTag("hole", {5}, {});
    grid.addTag("crease", {6, 7, 8}, {3});
    grid.addTag("corner", {12}, {10});
    SurfaceBuild build = grid.build(m);
    REQUIRE(build.ok());
    INFO(build.warnings.size());
    REQUIRE(build.warnings.empty());
    REQUIRE(build.primitives.size() == n * n - 1);
    const auto grids = diceAll(std::move(build), DiceContext{camera, 256});
    forEachVertex(grids, [&](const ShadingGrid& g, int, int, size_t k) {
      REQUIRE(g.P[k].z == Approx(6).margin(1e-5));
    });
  }
}

// The edges of each face that another face continues, counted over the mesh, and the surface
// checked to go on smoothly past every one of them into that face: a step past the edge goes as
// far and the same way as a step up to it, and the derivatives and the normal past it are about
// those at it. A neighbour taken at the wrong edge, in the wrong direction along it or with its
// derivatives turned wrongly fails these.
int checkEdgesContinue(const Mesh& mesh) {
  const Camera camera = perspectiveCamera();
  const Matrix4 m = Matrix4::rotate(20, {1, 0, 0}) * Matrix4::translate({0.1f, -0.2f, 7});
  REQUIRE(!diceAll(mesh.build(m), DiceContext{camera, 64}).empty());
  // The primitives own the surface; a grid names it.
  const SurfaceBuild build = mesh.build(m);
  REQUIRE(!build.primitives.empty());
  const auto grid = build.primitives.front()->dice(DiceContext{camera, 64});
  const auto& surface = *static_cast<const reyes::ParametricSurface*>(grid->source);
  using Edge = reyes::ParametricSurface::Edge;
  int continuing = 0;
  constexpr float step = 1.0f / 64;
  for (int patch = 0; patch < surface.patchCount(); ++patch)
    for (Edge edge : {Edge::U0, Edge::U1, Edge::V0, Edge::V1}) {
      if (!surface.continuesPast(patch, edge)) continue;
      ++continuing;
      // Away from the corners, where vertices of valence other than 4 bend the faces'
      // parameter lines apart.
      for (float t : {0.25f, 0.5f, 0.75f}) {
        // (u, v) at distance d outward from the edge at t along it.
        const auto at = [&](float d) {
          switch (edge) {
            case Edge::U0:
              return std::pair{-d, t};
            case Edge::U1:
              return std::pair{1 + d, t};
            case Edge::V0:
              return std::pair{t, -d};
            case Edge::V1:
              return std::pair{t, 1 + d};
          }
          return std::pair{t, t};
        };
        const auto eval = [&](float d) {
          const auto [u, v] = at(d);
          return surface.evaluate(patch, u, v);
        };
        const reyes::SurfacePoint in = eval(-step), on = eval(0), past = eval(step);
        INFO("patch " << patch << " edge " << static_cast<int>(edge) << " t " << t);
        const Vec3 before = on.P - in.P, after = past.P - on.P;
        REQUIRE(length(before) > 0);
        const auto cosine = [](Vec3 a, Vec3 b) { return dot(a, b) / (length(a) * length(b)); };
        CHECK(length(after) / length(before) == Approx(1).margin(0.3));
        CHECK(cosine(after, before) > 0.9f);
        CHECK(cosine(past.dPdu, on.dPdu) > 0.9f);
        CHECK(cosine(past.dPdv, on.dPdv) > 0.9f);
        CHECK(cosine(cross(past.dPdu, past.dPdv), cross(on.dPdu, on.dPdv)) > 0.97f);
      }
    }
  return continuing;
}

TEST_CASE("SubdivisionMesh: opaque faces go on past the edges they share",
          "[surfaces][subdivision]") {
  // Grids reach over the edges that continuesPast() names (SurfacePatch::overlappingRange), so
  // that faces diced at different rates leave no cracks between them; diceAll checks that the
  // grids stay within their bounds.
  SECTION("a cube's quads: every edge") {
    Mesh mesh = cube();
    mesh.opaque = true;
    CHECK(checkEdgesContinue(mesh) == 6 * 4);
  }
  SECTION("faces that are not quads: their quadrants, and quads across half their edges") {
    // Ptex splits a face that is not a quad into quadrants; a quad's edge meets half an edge of
    // each of two of them.
    Mesh prismMesh = prism();  // 10 pentagon quadrants, 5 quads
    prismMesh.opaque = true;
    CHECK(checkEdgesContinue(prismMesh) == (10 + 5) * 4);
    Mesh pyramidMesh = pyramid();  // a quad and 12 triangle quadrants
    pyramidMesh.opaque = true;
    CHECK(checkEdgesContinue(pyramidMesh) == (1 + 12) * 4);
  }
  SECTION("not at the mesh's boundary") {
    Mesh grid;
    constexpr int n = 3;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        grid.points.push_back({float(i) - 1.5f, float(j) - 1.5f, 0.3f * float((i + j) % 2)});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int v = j * (n + 1) + i;
        grid.nvertices.push_back(4);
        grid.vertices.insert(grid.vertices.end(), {v, v + 1, v + n + 2, v + n + 1});
      }
    grid.addTag("interpolateboundary", {}, {});
    grid.opaque = true;
    CHECK(checkEdgesContinue(grid) == 2 * (2 * n * (n - 1)));  // both sides of inner edges
  }
  SECTION("nowhere when the surface is not opaque") {
    // The hider counts a layer seen twice as one only within a patch.
    CHECK(checkEdgesContinue(cube()) == 0);
  }
}

TEST_CASE("SubdivisionMesh: bad input is reported, never a crash", "[surfaces][subdivision]") {
  const Camera camera = perspectiveCamera();
  const auto fails = [](const Mesh& mesh, const std::string& text,
                        std::string_view scheme = "catmull-clark") {
    const SurfaceBuild b = mesh.build(Matrix4::translate({0, 0, 5}), scheme);
    INFO(b.error.text);
    REQUIRE_FALSE(b.ok());
    REQUIRE(b.primitives.empty());
    REQUIRE(b.error.text.find(text) != std::string::npos);
  };
  fails(cube(), "scheme \"loop\" is not supported", "loop");
  Mesh m = cube();
  m.nvertices[2] = 2;
  fails(m, "face 2 has 2 vertices");
  m = cube();
  m.vertices.pop_back();
  fails(m, "add up to 24");
  m = cube();
  m.vertices[5] = 8;
  fails(m, "the faces use 9 points");
  m = cube();
  m.vertices[5] = std::numeric_limits<int>::max();
  fails(m, "the faces use 2147483648 points but \"P\" has 8");
  m = cube();
  m.vertices[5] = -3;
  fails(m, "negative");
  m = cube();
  m.vertices[1] = m.vertices[0];
  fails(m, "face 0 uses vertex 0 twice");
  m = cube();
  m.points[3].y = kNaN;
  fails(m, "not finite");
  m = cube();
  m.tags.names = {"crease"};
  m.tags.argCounts = {2};
  fails(m, "two argument counts");
  m.tags.argCounts = {2, 1};
  fails(m, "more arguments than the tag arrays hold");
  m.tags.ints = {0, 1, 2};
  m.tags.floats = {1};
  fails(m, "more arguments than the tags use");

  // Bad tags are ignored with a warning.
  m = cube();
  m.addTag("crease", {0, 99}, {2});
  m.addTag("corner", {1}, {-1});
  m.addTag("interpolateboundary", {7}, {});
  m.addTag("smoothtriangles", {}, {});
  SurfaceBuild warned = m.build(Matrix4::translate({0, 0, 5}));
  REQUIRE(warned.ok());
  REQUIRE(warned.primitives.size() == 6);
  CHECK(hasWarningContaining(warned, "tag \"crease\" has a vertex index out of range"));
  CHECK(hasWarningContaining(warned, "tag \"corner\" has a sharpness"));
  CHECK(hasWarningContaining(warned, "mode 7"));
  CHECK(hasWarningContaining(warned, "tag \"smoothtriangles\" is not supported"));

  // A crease along a pair that is no edge: OpenSubdiv's complaint becomes a warning.
  m = cube();
  m.addTag("crease", {0, 7}, {2});
  SurfaceBuild notEdge = m.build(Matrix4::translate({0, 0, 5}));
  REQUIRE(notEdge.ok());
  CHECK(hasWarningContaining(notEdge, "OpenSubdiv"));

  // Valid but degenerate meshes build and dice with finite values, or have no faces.
  Mesh empty;
  REQUIRE(empty.build().ok());
  REQUIRE(empty.build().primitives.empty());
  Mesh collapsed = cube();
  for (Vec3& p : collapsed.points)
    p = {0, 0, 0};
  Mesh triangle;
  triangle.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  triangle.nvertices = {3};
  triangle.vertices = {0, 1, 2};
  triangle.addTag("interpolateboundary", {}, {});
  Mesh fin = cube();  // three faces on one edge: non-manifold
  fin.points.push_back({0, -2, -2});
  fin.points.push_back({0, -2, 0});
  fin.nvertices.push_back(4);
  fin.vertices.insert(fin.vertices.end(), {0, 1, 9, 8});
  for (const Mesh& mesh : {collapsed, triangle, fin}) {
    SurfaceBuild build = mesh.build(Matrix4::translate({0, 0, 5}));
    REQUIRE(build.ok());
    for (auto& prim : build.primitives) {
      const auto grid = prim->dice(DiceContext{camera, 256});
      for (size_t k = 0; k < grid->pointCount(); ++k) {
        REQUIRE(shading::isFinite(grid->P[k]));
        REQUIRE(shading::isFinite(grid->N[k]));
      }
    }
  }
}

}  // namespace
