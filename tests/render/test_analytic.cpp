// Analytic scenes with known pictures: a matte sphere lit from the eye, constant surfaces, the
// coverage of strands and surfaces. No references. (tests/render/test_lighting.cpp checks the
// lights themselves.)
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "render_test_support.h"

namespace {

using rtest::renderRib;

const float kKd = 0.8f;
const float kCs[3] = {0.5f, 0.25f, 1.0f};

// A distant light at the eye with irradiance pi, declared where world space is camera space:
// it stands in for the headlight these tests were written against. A matte surface facing it
// shows Kd*Cs*cos(N, -z), exactly Kd*Cs where it faces the eye.
const char* kLightFromTheEye =
    "LightSource \"distantlight\" 1 \"point from\" [0 0 0] \"point to\" [0 0 1] "
    "\"float intensity\" [3.14159265]\n";

// 65x65 so that the centre of pixel (32, 32) is the centre of the screen.
std::string sphereScene(const std::string& projection, float radius, float distance,
                        const std::string& shadingRate = "1") {
  return "version 3.04\nFormat 65 65 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShadingRate " +
         shadingRate + "\nProjection " + projection + "\nScreenWindow -1 1 -1 1\nWorldBegin\n" +
         kLightFromTheEye + "Translate 0 0 " + std::to_string(distance) +
         "\nColor [0.5 0.25 1]\nSurface \"matte\" \"float Kd\" [0.8]\nSphere " +
         std::to_string(radius) + " " + std::to_string(-radius) + " " + std::to_string(radius) +
         " 360\nWorldEnd\n";
}

// Shading checked on the unpremultiplied colour, so that a crack (see "no cracks" below) does
// not hide or fake a shading error; coverage is checked separately.
void checkPixel(const reyes::Pixel& p, float scale, double tolerance) {
  REQUIRE(p.a > 0.5f);
  CHECK(p.r / p.a == Approx(kKd * kCs[0] * scale).epsilon(tolerance));
  CHECK(p.g / p.a == Approx(kKd * kCs[1] * scale).epsilon(tolerance));
  CHECK(p.b / p.a == Approx(kKd * kCs[2] * scale).epsilon(tolerance));
}

// Pixels well inside the silhouette (r < 0.9 R) whose alpha is not 1.
int interiorHoles(const reyes::Framebuffer& fb, double radiusPixels, std::string& where) {
  int holes = 0;
  for (int y = 0; y < fb.height(); ++y)
    for (int x = 0; x < fb.width(); ++x) {
      const double dx = x + 0.5 - fb.width() / 2.0, dy = y + 0.5 - fb.height() / 2.0;
      if (std::sqrt(dx * dx + dy * dy) > 0.9 * radiusPixels) continue;
      const float a = fb.at(x, y).a;
      if (a != 1.0f) {
        ++holes;
        if (holes <= 10)
          where += " (" + std::to_string(x) + "," + std::to_string(y) + ")=" + std::to_string(a);
      }
    }
  return holes;
}

void checkBackground(const reyes::Pixel& p) {
  CHECK(p.r == 0.0f);
  CHECK(p.g == 0.0f);
  CHECK(p.b == 0.0f);
  CHECK(p.a == 0.0f);
}

}  // namespace

TEST_CASE("orthographic matte sphere lit from the eye is Kd*Cs*cos", "[render][analytic]") {
  const float radius = 0.8f;  // screen units; 2/65 per pixel
  const auto r = renderRib(sphereScene("\"orthographic\"", radius, 5));
  REQUIRE(r.errors == 0);
  REQUIRE(r.image.width() == 65);
  REQUIRE(r.image.height() == 65);
  INFO(r.messages);

  SECTION("centre pixel") {
    checkPixel(r.image.at(32, 32), 1.0f, 0.01);
    CHECK(r.image.at(32, 32).a == 1.0f);
  }

  SECTION("radial falloff away from the silhouette") {
    const double pixelsPerUnit = 65.0 / 2.0;
    const double radiusPixels = radius * pixelsPerUnit;  // 26
    for (int y = 0; y < 65; ++y)
      for (int x = 0; x < 65; ++x) {
        const double dx = x + 0.5 - 32.5, dy = y + 0.5 - 32.5;
        const double rr = std::sqrt(dx * dx + dy * dy) / radiusPixels;
        if (rr > 0.85) continue;  // the silhouette and the steep falloff near it
        INFO("pixel " << x << ", " << y << ", r/R = " << rr);
        checkPixel(r.image.at(x, y), static_cast<float>(std::sqrt(1 - rr * rr)), 0.02);
      }
  }

  SECTION("background is empty") {
    for (const auto& [x, y] : {std::pair{0, 0}, {64, 0}, {0, 64}, {64, 64}, {32, 2}, {2, 32}}) {
      INFO("pixel " << x << ", " << y);
      checkBackground(r.image.at(x, y));
      CHECK(std::isinf(r.image.at(x, y).z));
    }
  }

  SECTION("depth of the front of the sphere") {
    CHECK(r.image.at(32, 32).z == Approx(5 - radius).epsilon(0.01));
  }
}

// Regression: pieces of a split patch diced at different rates used to leave pinholes at their
// T-junctions (alpha 15/16 at e.g. (35,23) of sphereScene() at ShadingRate 1); their grids now
// overlap by a quarter micropolygon. Expected alpha 1 everywhere inside the silhouette.
TEST_CASE("opaque matte sphere has no cracks", "[render][analytic]") {
  for (const char* rate : {"0.25", "1", "4"}) {
    INFO("ShadingRate " << rate);
    const auto r = renderRib(sphereScene("\"orthographic\"", 0.8f, 5, rate));
    REQUIRE(r.errors == 0);
    std::string where;
    const int holes = interiorHoles(r.image, 0.8 * 65 / 2.0, where);
    INFO("holes:" << where);
    CHECK(holes == 0);
  }
}

namespace {

// A constant surface of opacity `opacity` split into pieces of at most 16 micropolygons, so that
// it has seams everywhere; 4x4 samples and a box filter make a pixel's alpha the mean of its own
// samples.
std::string splitSurfaceScene(const std::string& geometry, float opacity) {
  const std::string o = std::to_string(opacity);
  return "version 3.04\nFormat 96 96 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
         "ShadingRate 1\nOption \"limits\" \"gridsize\" [16]\n"
         "Projection \"perspective\" \"fov\" [40]\nWorldBegin\nSurface \"constant\"\n"
         "Opacity [" +
         o + " " + o + " " + o + "]\n" + geometry + "WorldEnd\n";
}

struct SplitSurface {
  const char* name;
  const char* geometry;
  int layers;  // in front of one another everywhere inside the silhouette
};

const SplitSurface kSplitSurfaces[] = {
    {"sphere", "Translate 0 0 3.5\nRotate 90 1 0 0\nSphere 1 -1 1 360\n", 2},
    {"disk", "Translate 0 0 3\nRotate 30 1 0 0\nDisk 0 1 360\n", 1},
    {"subdivision cube",
     "Translate 0 0 4\nRotate 30 1 1 0\n"
     "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] "
     "[0 1 3 2 2 3 5 4 4 5 7 6 6 7 1 0 1 7 5 3 6 0 2 4] [\"interpolateboundary\"] [0 0] [] [] "
     "\"P\" [-1 -1 1 1 -1 1 -1 1 1 1 1 1 -1 1 -1 1 1 -1 -1 -1 -1 1 -1 -1]\n",
     2},
};

// Pixels at least two pixels inside the silhouette of `opaque`: every pixel of their 5x5
// neighbourhood is covered at least in part.
std::vector<std::pair<int, int>> wellInside(const reyes::Framebuffer& opaque) {
  std::vector<std::pair<int, int>> inside;
  for (int y = 2; y < opaque.height() - 2; ++y)
    for (int x = 2; x < opaque.width() - 2; ++x) {
      bool covered = true;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          covered = covered && opaque.at(x + dx, y + dy).a > 0;
      if (covered) inside.emplace_back(x, y);
    }
  return inside;
}

}  // namespace

// Pieces of a split patch overlap at their seams so that T-junctions leave no pinholes; the
// hider counts a layer seen twice there once (reyes/hider.h). Before it did, a sphere at opacity
// 0.3 read alpha up to 0.70 along its seams instead of 1 - 0.7^2 = 0.51.
TEST_CASE("split surfaces have no pinholes and no seams when semi-transparent",
          "[render][analytic]") {
  for (const SplitSurface& shape : kSplitSurfaces) {
    INFO(shape.name);
    const auto opaque = renderRib(splitSurfaceScene(shape.geometry, 1));
    const auto transparent = renderRib(splitSurfaceScene(shape.geometry, 0.3f));
    REQUIRE(opaque.errors == 0);
    REQUIRE(transparent.errors == 0);
    const std::vector<std::pair<int, int>> inside = wellInside(opaque.image);
    REQUIRE(inside.size() > 2000);
    const float expected = 1 - static_cast<float>(std::pow(0.7, shape.layers));
    int pinholes = 0, seams = 0;
    std::string where;
    for (const auto& [x, y] : inside) {
      const float a = transparent.image.at(x, y).a;
      pinholes += opaque.image.at(x, y).a != 1;
      if (std::abs(a - expected) > 1e-5f) {
        if (++seams <= 10)
          where += " (" + std::to_string(x) + "," + std::to_string(y) + ")=" + std::to_string(a);
      }
    }
    INFO(inside.size() << " pixels inside, expected alpha " << expected << "; off:" << where);
    CHECK(pinholes == 0);
    CHECK(seams == 0);
  }
}

TEST_CASE("perspective matte sphere: centre pixel is Kd*Cs", "[render][analytic]") {
  // The light shines along +z; at the centre pixel the sphere faces it and the eye.
  const auto r = renderRib(sphereScene("\"perspective\" \"fov\" [30]", 1, 6));
  REQUIRE(r.errors == 0);
  INFO(r.messages);
  checkPixel(r.image.at(32, 32), 1.0f, 0.01);
  checkBackground(r.image.at(0, 0));
  checkBackground(r.image.at(64, 64));
}

TEST_CASE("matte sphere centre is independent of the shading rate", "[render][analytic]") {
  for (const char* rate : {"0.25", "4"}) {
    INFO("ShadingRate " << rate);
    const auto r = renderRib(sphereScene("\"orthographic\"", 0.8f, 5, rate));
    REQUIRE(r.errors == 0);
    checkPixel(r.image.at(32, 32), 1.0f, 0.01);
  }
}

TEST_CASE("a constant-shaded square gives exactly its colour", "[render][analytic]") {
  // ScreenWindow 0 32 0 32 on a 32x32 image: one screen unit per pixel, raster y = 32 - y.
  const std::string rib =
      "version 3.04\nFormat 32 32 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShadingRate 1\n"
      "Projection \"orthographic\"\nScreenWindow 0 32 0 32\nWorldBegin\n"
      "Color [0.3 0.6 0.9]\nSurface \"constant\"\n"
      "Polygon \"P\" [8 8 3  24 8 3  24 24 3  8 24 3]\nWorldEnd\n";
  const auto r = renderRib(rib);
  REQUIRE(r.errors == 0);
  INFO(r.messages);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      INFO("pixel " << x << ", " << y);
      const reyes::Pixel& p = r.image.at(x, y);
      if (x >= 8 && x < 24 && y >= 8 && y < 24) {
        // "Exactly" up to the rounding of the filter's weighted sum of 16 samples.
        CHECK(p.r == Approx(0.3f).epsilon(1e-6));
        CHECK(p.g == Approx(0.6f).epsilon(1e-6));
        CHECK(p.b == Approx(0.9f).epsilon(1e-6));
        CHECK(p.a == Approx(1.0f).epsilon(1e-6));
        CHECK(p.z == Approx(3.0f));
      } else {
        checkBackground(p);
      }
    }
}

namespace {

// A straight horizontal strand from x = 12 to x = 52 at y = 32.3 (screen units = pixels) with
// width w, seen face-on: its alpha sums to w * 40 pixels.
std::string strandScene(const std::string& basis, float width, const std::string& shadingRate) {
  std::string curves;
  if (basis == "linear") {
    curves = "Curves \"linear\" [2] \"nonperiodic\" \"P\" [12 32.3 5  52 32.3 5]";
  } else if (basis == "bezier") {
    curves =
        "Basis \"bezier\" 3 \"bezier\" 3\n"
        "Curves \"cubic\" [4] \"nonperiodic\" \"P\" "
        "[12 32.3 5  25.3333 32.3 5  38.6667 32.3 5  52 32.3 5]";
  } else {  // b-spline: a uniform collinear control polygon; the segment spans P1+..P2 thirds
    // Control points a, a+d, a+2d, a+3d give a curve from a+d to a+2d: a = -28, d = 40.
    curves =
        "Basis \"b-spline\" 1 \"b-spline\" 1\n"
        "Curves \"cubic\" [4] \"nonperiodic\" \"P\" [-28 32.3 5  12 32.3 5  52 32.3 5  92 32.3 5]";
  }
  return "version 3.04\nFormat 64 64 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
         "ShadingRate " +
         shadingRate +
         "\nProjection \"orthographic\"\nScreenWindow 0 64 0 64\n"
         "WorldBegin\nColor [1 1 1]\nSurface \"constant\"\n" +
         curves + " \"constantwidth\" [" + std::to_string(width) + "]\nWorldEnd\n";
}

double alphaSum(const reyes::Framebuffer& fb) {
  double sum = 0;
  for (const reyes::Pixel& p : fb.pixels())
    sum += p.a;
  return sum;
}

}  // namespace

TEST_CASE("a straight strand's alpha sums to width times length", "[render][analytic][curves]") {
  for (const char* basis : {"linear", "bezier", "b-spline"})
    for (const char* rate : {"0.25", "1", "4"})
      for (const float width : {0.5f, 2.0f}) {
        INFO("basis " << basis << ", ShadingRate " << rate << ", width " << width);
        const auto r = renderRib(strandScene(basis, width, rate));
        REQUIRE(r.errors == 0);
        INFO(r.messages);
        CHECK(alphaSum(r.image) == Approx(width * 40.0).epsilon(0.01));
        // Constant white: where the strand covers a pixel fully, colour equals alpha equals 1.
        for (const reyes::Pixel& p : r.image.pixels()) {
          CHECK(p.r == Approx(p.a).margin(1e-6));
          CHECK(p.a <= 1.0f + 1e-6f);
        }
      }
}

TEST_CASE("curve segments that do not join are drawn apart", "[render][analytic][curves]") {
  // Two power segments: strokes from x = -1 to 0 at y = 0.5 (row 12) and y = -0.5 (row 36).
  const auto r = renderRib(
      "Format 64 48 1\nPixelFilter \"box\" 1 1\nProjection \"orthographic\"\nWorldBegin\n"
      "Surface \"constant\"\nTranslate 0 0 1\nBasis \"bezier\" 3 \"power\" 4\n"
      "Curves \"cubic\" [8] \"nonperiodic\" \"P\" [0 0 0 0 0 0 1 0 0 -1 0.5 0  0 0 0 0 0 0 1 0 0 "
      "-1 -0.5 0] \"constantwidth\" [0.05]\nWorldEnd\n");
  REQUIRE(r.errors == 0);
  CHECK(r.image.at(20, 12).a > 0);
  CHECK(r.image.at(20, 35).a + r.image.at(20, 36).a > 0);
  for (int y = 14; y <= 34; ++y)
    for (int x = 0; x < r.image.width(); ++x) {
      INFO("pixel " << x << ", " << y);
      CHECK(r.image.at(x, y).a == 0);
    }
}

TEST_CASE("semi-transparent strands composite front to back", "[render][analytic][opacity]") {
  // Red (Os 0.5) at z = 2 over green (Os 0.5) at z = 3, both constant: where they cross,
  // premultiplied colour = 0.5*red + 0.5*0.5*green and alpha = 0.75.
  const std::string rib =
      "version 3.04\nFormat 32 32 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShadingRate 1\n"
      "Projection \"orthographic\"\nScreenWindow 0 32 0 32\nWorldBegin\nOpacity [0.5 0.5 0.5]\n"
      "Surface \"constant\"\n"
      "AttributeBegin\nColor [0 1 0]\n"
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [14 2 3  14 30 3] \"constantwidth\" [4]\n"
      "AttributeEnd\n"
      "AttributeBegin\nColor [1 0 0]\n"
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [2 18 2  30 18 2] \"constantwidth\" [4]\n"
      "AttributeEnd\nWorldEnd\n";
  const auto r = renderRib(rib);
  REQUIRE(r.errors == 0);
  // Rows 12..15 are the red strand, columns 12..15 the green one.
  for (int y = 12; y < 16; ++y)
    for (int x = 12; x < 16; ++x) {
      INFO("pixel " << x << ", " << y);
      const reyes::Pixel& p = r.image.at(x, y);
      CHECK(p.r == Approx(0.5).margin(1e-5));
      CHECK(p.g == Approx(0.25).margin(1e-5));
      CHECK(p.b == Approx(0.0).margin(1e-6));
      CHECK(p.a == Approx(0.75).margin(1e-5));
    }
  const reyes::Pixel& redOnly = r.image.at(4, 13);
  CHECK(redOnly.r == Approx(0.5).margin(1e-5));
  CHECK(redOnly.a == Approx(0.5).margin(1e-5));
  const reyes::Pixel& greenOnly = r.image.at(13, 4);
  CHECK(greenOnly.g == Approx(0.5).margin(1e-5));
  CHECK(greenOnly.a == Approx(0.5).margin(1e-5));
}

TEST_CASE("curve coverage: a strand's share of each pixel, hidden where a surface is in front",
          "[render][analytic][opacity]") {
  // A lit hair strand (Os 0.5, rows 12..15) over a matte backdrop at z = 5, with an opaque card
  // at z = 2 in front of the right half of the image.
  const std::string rib =
      "version 3.04\nFormat 32 32 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShadingRate 1\n"
      "Projection \"orthographic\"\nScreenWindow 0 32 0 32\nWorldBegin\n" +
      std::string(kLightFromTheEye) +
      "Surface \"matte\"\nPolygon \"P\" [0 0 5  32 0 5  32 32 5  0 32 5]\n"
      "Polygon \"P\" [16 0 2  32 0 2  32 32 2  16 32 2]\n"
      "AttributeBegin\nOpacity [0.5 0.5 0.5]\nSurface \"hair\"\n"
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [2 18 3  30 18 3] \"constantwidth\" [4]\n"
      "AttributeEnd\nWorldEnd\n";
  const auto lit = renderRib(rib);
  const auto coverage =
      renderRib(rib, [](reyes::Camera&, reyes::RenderOptions& o) { o.curveCoverage = true; });
  REQUIRE(lit.errors == 0);
  REQUIRE(coverage.errors == 0);
  CHECK(coverage.stats.shading.lighting.shadowRays == 0);
  const auto check = [&](int x, int y, float expected) {
    INFO("pixel " << x << ", " << y);
    const reyes::Pixel& p = coverage.image.at(x, y);
    CHECK(p.r == Approx(expected).margin(1e-5));
    CHECK(p.g == Approx(expected).margin(1e-5));
    CHECK(p.b == Approx(expected).margin(1e-5));
    CHECK(p.a == Approx(1).margin(1e-5));
  };
  check(8, 13, 0.5f);  // the strand, half opaque, over the backdrop
  check(8, 4, 0);      // the backdrop alone
  check(24, 13, 0);    // the card in front of the strand
  // The same pixel samples as the lit image: alpha is the same everywhere.
  bool litHair = false;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      CHECK(coverage.image.at(x, y).a == lit.image.at(x, y).a);
      litHair = litHair || lit.image.at(x, y).r != lit.image.at(x, 4).r;
    }
  CHECK(litHair);
}

TEST_CASE("Sides 1 hides the back of a surface, Sides 2 shows it", "[render][analytic]") {
  // The camera at the centre of a sphere sees only its inside: the back of a surface whose
  // front is outside. From outside, the front is seen with either setting.
  const auto scene = [](const std::string& sides, float distance) {
    return "version 3.04\nFormat 16 16 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
           "Projection \"perspective\" \"fov\" [60]\nWorldBegin\nSides " +
           sides + "\nTranslate 0 0 " + std::to_string(distance) +
           "\nSurface \"constant\"\nSphere 5 -5 5 360\nWorldEnd\n";
  };
  const auto meanAlpha = [](const rtest::InProcessRender& r) {
    double sum = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        sum += r.image.at(x, y).a;
    return sum / 256;
  };
  const auto insideOneSided = renderRib(scene("1", 0));
  const auto insideTwoSided = renderRib(scene("2", 0));
  const auto outsideOneSided = renderRib(scene("1", 40));
  const auto outsideTwoSided = renderRib(scene("2", 40));
  REQUIRE(insideOneSided.errors == 0);
  CHECK(meanAlpha(insideOneSided) == 0);
  CHECK(meanAlpha(insideTwoSided) == Approx(1));
  CHECK(insideOneSided.stats.hider.backFacing > 0);
  CHECK(meanAlpha(outsideOneSided) > 0.02);  // a disc about 1.7 pixels in radius
  CHECK(meanAlpha(outsideOneSided) == Approx(meanAlpha(outsideTwoSided)));
  CHECK(outsideOneSided.stats.hider.backFacing > 0);  // its far half
}

namespace {

struct ClosedMesh {
  const char* name;
  const char* rib;  // a SubdivisionMesh request
};

const ClosedMesh kClosedMeshes[] = {
    {"cube",
     "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] "
     "[0 1 3 2 2 3 5 4 4 5 7 6 6 7 1 0 1 7 5 3 6 0 2 4] [\"interpolateboundary\"] [0 0] [] [] "
     "\"P\" [-1 -1 1 1 -1 1 -1 1 1 1 1 1 -1 1 -1 1 1 -1 -1 -1 -1 1 -1 -1]\n"},
    // Two pentagons, each split into quadrants around a vertex of valence 5, and five quads
    // that meet half an edge of two quadrants each.
    {"pentagonal prism",
     "SubdivisionMesh \"catmull-clark\" [5 5 4 4 4 4 4] "
     "[4 3 2 1 0 5 6 7 8 9 0 1 6 5 1 2 7 6 2 3 8 7 3 4 9 8 4 0 5 9] [\"interpolateboundary\"] "
     "[0 0] [] [] \"P\" [1 0 -1 0.309017 0.951057 -1 -0.809017 0.587785 -1 -0.809017 -0.587785 -1 "
     "0.309017 -0.951057 -1 1 0 1 0.309017 0.951057 1 -0.809017 0.587785 1 -0.809017 -0.587785 1 "
     "0.309017 -0.951057 1]\n"},
};

}  // namespace

TEST_CASE("subdivision meshes have no pinholes between their faces", "[render][analytic]") {
  // Faces of a limit surface are diced at their own rates, so the chords of one along a shared
  // curved edge leave slivers open against the other; opaque faces reach over their shared
  // edges (ParametricSurface::continuesPast) to cover them. One-sided, so that a gap shows the
  // background rather than the far side: a pixel with alpha < 1 surrounded by fully covered
  // ones. Before the faces reached over, the cube's six renders had 3, 5, 5, 0, 10 and 19 such
  // pixels and the prism's 0, 6, 8, 0, 3 and 4, more at coarse shading rates; reaching over
  // corners as well as edges left one at a pentagon's centre in three of the prism's.
  for (const ClosedMesh& mesh : kClosedMeshes)
    for (const char* rotation : {"30 1 1 0", "17 0.2 1 0.5"})
      for (const char* rate : {"1", "4", "16"}) {
        INFO(mesh.name << ", Rotate " << rotation << ", ShadingRate " << rate);
        const std::string rib =
            std::string(
                "version 3.04\nFormat 256 256 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
                "ShadingRate ") +
            rate +
            "\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\nTranslate 0 0 4.5\n"
            "Rotate " +
            rotation + "\nSides 1\nSurface \"matte\"\n" + mesh.rib + "WorldEnd\n";
        const auto r = renderRib(rib);
        REQUIRE(r.errors == 0);
        int covered = 0, holes = 0;
        std::string where;
        for (int y = 1; y < 255; ++y)
          for (int x = 1; x < 255; ++x) {
            if (r.image.at(x, y).a >= 1) {
              ++covered;
              continue;
            }
            bool surrounded = true;
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx)
                if ((dx || dy) && r.image.at(x + dx, y + dy).a < 1) surrounded = false;
            if (surrounded && ++holes <= 10)
              where += " (" + std::to_string(x) + "," + std::to_string(y) + ")";
          }
        INFO("holes:" << where);
        CHECK(covered > 10000);  // the mesh fills a good part of the frame
        CHECK(holes == 0);
      }
}
