// The procedural hair generator behind hairgen: determinism, the shapes the styles promise, and
// RIB that follows the RiCurves counting rules (rib.md, "Curves").
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <catch2/catch.hpp>

#include "app/hair_generator.h"

namespace {

using app::HairParams;
using app::HairStyle;
using app::StrandGeometry;
using shading::Vec3;

HairParams smallHair(HairStyle style, int strands = 200) {
  HairParams p = HairParams::defaultsFor(style);
  p.strands = strands;
  p.seed = 7;
  return p;
}

StrandGeometry strandOf(const HairParams& p, int index) {
  StrandGeometry g;
  app::buildStrand(p, app::strandTraits(p, index), g);
  return g;
}

std::string ribOf(const HairParams& p, bool archive) {
  std::ostringstream out;
  app::RibSceneOptions options;
  options.archive = archive;
  REQUIRE(app::writeHairRib(out, p, options));
  return out.str();
}

// --- A light RIB reader: enough to check the structure of what the generator writes. ---------

using Array = std::variant<std::vector<double>, std::vector<std::string>>;
using Argument = std::variant<double, std::string, Array>;

struct Request {
  std::string name;
  std::vector<Argument> args;
};

bool isDelimiter(char c) {
  return std::isspace(static_cast<unsigned char>(c)) || c == '"' || c == '[' || c == ']' ||
         c == '#';
}

// Splits `text` into requests. Fails the test on anything that is not a word, a number, a
// string or a flat, homogeneous array.
std::vector<Request> parseRib(const std::string& text) {
  std::vector<Request> requests;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  bool inArray = false;
  auto addArgument = [&](Argument a) {
    REQUIRE(!requests.empty());
    requests.back().args.push_back(std::move(a));
  };
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '#') {
      i = std::min(text.find('\n', i), text.size());
    } else if (c == '[') {
      REQUIRE_FALSE(inArray);
      inArray = true;
      numbers.clear();
      strings.clear();
      ++i;
    } else if (c == ']') {
      REQUIRE(inArray);
      REQUIRE((numbers.empty() || strings.empty()));
      inArray = false;
      addArgument(strings.empty() ? Array(numbers) : Array(strings));
      ++i;
    } else if (c == '"') {
      const size_t end = text.find('"', i + 1);
      REQUIRE(end != std::string::npos);
      std::string s = text.substr(i + 1, end - i - 1);
      if (inArray) {
        strings.push_back(std::move(s));
      } else {
        addArgument(std::move(s));
      }
      i = end + 1;
    } else {
      size_t end = i;
      while (end < text.size() && !isDelimiter(text[end]))
        ++end;
      const std::string word = text.substr(i, end - i);
      if (std::isalpha(static_cast<unsigned char>(c))) {
        REQUIRE_FALSE(inArray);
        requests.push_back({word, {}});
      } else {
        double value = 0;
        const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
        INFO("token '" << word << "'");
        REQUIRE(ec == std::errc());
        REQUIRE(ptr == word.data() + word.size());
        REQUIRE(std::isfinite(value));
        if (inArray) {
          numbers.push_back(value);
        } else {
          addArgument(value);
        }
      }
      i = end;
    }
  }
  REQUIRE_FALSE(inArray);
  return requests;
}

const std::string& stringArg(const Request& r, size_t i) {
  REQUIRE(i < r.args.size());
  REQUIRE(std::holds_alternative<std::string>(r.args[i]));
  return std::get<std::string>(r.args[i]);
}

const std::vector<double>& numberArray(const Request& r, size_t i) {
  REQUIRE(i < r.args.size());
  REQUIRE(std::holds_alternative<Array>(r.args[i]));
  const Array& a = std::get<Array>(r.args[i]);
  REQUIRE(std::holds_alternative<std::vector<double>>(a));
  return std::get<std::vector<double>>(a);
}

// The values of parameter `token` in the parameter list that starts at argument `first`.
const std::vector<double>& parameter(const Request& r, size_t first, const std::string& token) {
  for (size_t i = first; i + 1 < r.args.size(); i += 2) {
    if (stringArg(r, i) == token) return numberArray(r, i + 1);
  }
  FAIL("no parameter " << token << " in " << r.name);
  throw std::logic_error("unreachable");
}

size_t countRequests(const std::vector<Request>& requests, const std::string& name) {
  return static_cast<size_t>(std::count_if(requests.begin(), requests.end(),
                                           [&](const Request& r) { return r.name == name; }));
}

const Request& onlyRequest(const std::vector<Request>& requests, const std::string& name) {
  REQUIRE(countRequests(requests, name) == 1);
  return *std::find_if(requests.begin(), requests.end(),
                       [&](const Request& r) { return r.name == name; });
}

}  // namespace

TEST_CASE("the same seed gives identical hair and different seeds different hair", "[hairgen]") {
  for (HairStyle style : {HairStyle::Ball, HairStyle::Scalp}) {
    HairParams p = smallHair(style, 100);
    const std::string first = ribOf(p, false);
    CHECK(ribOf(p, false) == first);
    p.seed = 8;
    CHECK(ribOf(p, false) != first);
  }
}

TEST_CASE("a strand's shape does not depend on the order strands are generated in", "[hairgen]") {
  const HairParams p = smallHair(HairStyle::Scalp, 50);
  const StrandGeometry late = strandOf(p, 31);
  for (int i = 0; i < 31; ++i)
    strandOf(p, i);
  CHECK(strandOf(p, 31).knots == late.knots);
}

TEST_CASE("Curves counts follow the RiCurves rules for cubic b-splines", "[hairgen]") {
  for (int segments : {1, 2, 5, 16}) {
    HairParams p = smallHair(HairStyle::Ball, 37);
    p.segments = segments;
    const std::vector<Request> rib = parseRib(ribOf(p, true));
    const Request& basis = onlyRequest(rib, "Basis");
    REQUIRE(basis.args.size() == 4);
    CHECK(stringArg(basis, 0) == "b-spline");
    CHECK(std::get<double>(basis.args[1]) == 1);
    CHECK(stringArg(basis, 2) == "b-spline");
    CHECK(std::get<double>(basis.args[3]) == 1);

    const Request& curves = onlyRequest(rib, "Curves");
    CHECK(stringArg(curves, 0) == "cubic");
    CHECK(stringArg(curves, 2) == "nonperiodic");
    const std::vector<double>& nvertices = numberArray(curves, 1);
    REQUIRE(nvertices.size() == static_cast<size_t>(p.strands));
    size_t vertices = 0, varying = 0;
    for (double nv : nvertices) {
      REQUIRE(nv == segments + 3);
      vertices += static_cast<size_t>(nv);
      varying += static_cast<size_t>(nv) - 4 + 1 + 1;  // (nv - 4) / vstep + 1 segments, + 1
    }
    CHECK(parameter(curves, 3, "P").size() == 3 * vertices);
    CHECK(parameter(curves, 3, "width").size() == varying);
    CHECK(parameter(curves, 3, "uniform color Cs").size() == 3 * nvertices.size());
  }
}

TEST_CASE("a full scene uses only the requests of the RIB subset", "[hairgen]") {
  const std::set<std::string> allowed{
      "version",      "Format",    "PixelSamples", "PixelFilter", "ShadingRate", "Projection",
      "Display",      "Transform", "WorldBegin",   "WorldEnd",    "LightSource", "AttributeBegin",
      "AttributeEnd", "Color",     "Surface",      "Sphere",      "Basis",       "Curves"};
  const std::vector<Request> rib = parseRib(ribOf(smallHair(HairStyle::Scalp, 20), false));
  for (const Request& r : rib) {
    INFO(r.name);
    CHECK(allowed.contains(r.name));
  }
  CHECK(countRequests(rib, "AttributeBegin") == countRequests(rib, "AttributeEnd"));
  CHECK(onlyRequest(rib, "version").args.size() == 1);
  onlyRequest(rib, "WorldBegin");
  onlyRequest(rib, "WorldEnd");
  CHECK(numberArray(onlyRequest(rib, "Transform"), 0).size() == 16);

  std::set<std::string> lights, surfaces;
  for (const Request& r : rib) {
    if (r.name == "LightSource") lights.insert(stringArg(r, 0));
    if (r.name == "Surface") surfaces.insert(stringArg(r, 0));
  }
  CHECK(lights == std::set<std::string>{"distantlight", "envlight"});
  CHECK(surfaces == std::set<std::string>{"hair", "matte"});
  // The hair material applies to the curves: it comes after the sphere's block, before them.
  const auto hair = std::find_if(rib.begin(), rib.end(), [](const Request& r) {
    return r.name == "Surface" && std::get<std::string>(r.args[0]) == "hair";
  });
  const auto curves =
      std::find_if(rib.begin(), rib.end(), [](const Request& r) { return r.name == "Curves"; });
  CHECK(hair < curves);
}

TEST_CASE("an archive holds one attribute block with the hair and nothing of the scene",
          "[hairgen]") {
  const std::vector<Request> rib = parseRib(ribOf(smallHair(HairStyle::Ball, 20), true));
  REQUIRE(rib.size() == 4);
  CHECK(rib.front().name == "AttributeBegin");
  CHECK(rib[1].name == "Basis");
  CHECK(rib[2].name == "Curves");
  CHECK(rib.back().name == "AttributeEnd");
}

TEST_CASE("the camera sees the hair", "[hairgen]") {
  // The camera is framed on a sample of the strands: nearly every point of every strand, and
  // the whole sphere, must be inside the field of view.
  for (HairStyle style : {HairStyle::Ball, HairStyle::Scalp}) {
    const HairParams p = smallHair(style, 2000);
    const std::vector<Request> rib = parseRib(ribOf(p, false));
    const std::vector<double>& m = numberArray(onlyRequest(rib, "Transform"), 0);
    const double tanY = std::tan(shading::radians(15)), tanX = tanY * 1280 / 720;
    auto toCamera = [&](Vec3 w) {
      return std::array<double, 3>{w.x * m[0] + w.y * m[4] + w.z * m[8] + m[12],
                                   w.x * m[1] + w.y * m[5] + w.z * m[9] + m[13],
                                   w.x * m[2] + w.y * m[6] + w.z * m[10] + m[14]};
    };
    auto inView = [&](Vec3 w) {
      const auto [x, y, z] = toCamera(w);
      return z > 0 && std::abs(x / z) <= tanX && std::abs(y / z) <= tanY;
    };
    size_t seen = 0, total = 0;
    for (int i = 0; i < p.strands; ++i) {
      for (Vec3 k : strandOf(p, i).knots) {
        seen += inView(k);
        ++total;
      }
    }
    CHECK(seen >= 0.999 * total);
    for (Vec3 d : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}, Vec3{0, 0, 1},
                   Vec3{0, 0, -1}}) {
      CHECK(inView(d * p.radius));
    }
    // The world's +y is the image's up: the top of the sphere is higher on the screen.
    const auto top = toCamera({0, p.radius, 0}), bottom = toCamera({0, -p.radius, 0});
    CHECK(top[1] / top[2] > bottom[1] / bottom[2]);
    // ... and +x is to the right: the camera is not mirrored.
    const auto right = toCamera({p.radius, 0, 0}), left = toCamera({-p.radius, 0, 0});
    CHECK(right[0] / right[2] > left[0] / left[2]);
  }
}

TEST_CASE("widths taper from the root width to the tip width and stay positive", "[hairgen]") {
  HairParams p = smallHair(HairStyle::Ball);
  const std::vector<float> widths = app::strandWidths(p);
  REQUIRE(widths.size() == static_cast<size_t>(p.segments + 1));
  CHECK(widths.front() == p.rootWidth);
  CHECK(widths.back() == Approx(p.tipWidth));
  for (size_t k = 1; k < widths.size(); ++k) {
    CHECK(widths[k] <= widths[k - 1]);
    CHECK(widths[k] > 0);
  }
}

TEST_CASE("roots lie on the sphere, and scalp roots on the cap", "[hairgen]") {
  for (HairStyle style : {HairStyle::Ball, HairStyle::Scalp}) {
    HairParams p = smallHair(style, 2000);
    p.radius = 2.5f;
    const float minY = std::cos(shading::radians(app::kScalpCapDegrees)) * p.radius;
    int below = 0;
    for (int i = 0; i < p.strands; ++i) {
      const app::StrandTraits t = app::strandTraits(p, i);
      REQUIRE(shading::length(t.root) == Approx(p.radius).epsilon(1e-5));
      CHECK(strandOf(p, i).knots.front() == t.root);
      if (style == HairStyle::Scalp) REQUIRE(t.root.y >= minY - 1e-5f);
      below += t.root.y < 0;
    }
    // The roots cover the surface evenly: half the ball's roots are in its lower half.
    if (style == HairStyle::Ball) CHECK(std::abs(below - p.strands / 2) < p.strands / 50);
    if (style == HairStyle::Scalp) CHECK(below == 0);
  }
}

TEST_CASE("scalp strands droop under gravity, and without gravity they do not", "[hairgen]") {
  HairParams p = smallHair(HairStyle::Scalp, 500);
  auto meanDrop = [&] {
    double drop = 0;
    for (int i = 0; i < p.strands; ++i) {
      const StrandGeometry g = strandOf(p, i);
      drop += g.knots.front().y - g.knots.back().y;
    }
    return drop / p.strands;
  };
  const double drooping = meanDrop();
  CHECK(drooping > 0.5 * p.length);
  p.gravity = 0;
  p.bendDegrees = 0;
  const double stiff = meanDrop();
  CHECK(stiff < 0);  // without gravity strands grow out and up from the cap
  CHECK(drooping > stiff + 0.5 * p.length);
}

TEST_CASE("near the root a strand is stiff and grows out along its direction", "[hairgen]") {
  const HairParams p = smallHair(HairStyle::Scalp, 100);
  for (int i = 0; i < p.strands; ++i) {
    const StrandGeometry g = strandOf(p, i);
    const app::StrandTraits t = app::strandTraits(p, i);
    CHECK(shading::dot(g.tangents[0], t.direction) == Approx(1));
    CHECK(shading::dot(g.tangents[1], t.direction) > 0.9f);
  }
}

TEST_CASE("the curl is a helix of the given radius around the centre line", "[hairgen]") {
  HairParams p = smallHair(HairStyle::Ball, 100);
  p.curlRadius = 0.07f;
  p.segments = 32;
  for (int i = 0; i < p.strands; ++i) {
    const StrandGeometry g = strandOf(p, i);
    for (int k = 0; k <= p.segments; ++k) {
      const Vec3 offset = g.knots[k] - g.centreLine[k];
      const float expected = p.curlRadius * app::curlRamp(float(k) / float(p.segments));
      REQUIRE(shading::length(offset) == Approx(expected).margin(1e-5));
      REQUIRE(shading::length(offset) <= p.curlRadius * (1 + 1e-5f));
      // In the plane normal to the centre line, not along it.
      REQUIRE(std::abs(shading::dot(offset, g.tangents[k])) < 1e-5f);
    }
  }
}

TEST_CASE("the curl turns at the given frequency", "[hairgen]") {
  // With no bend and no gravity the centre line is straight and the rotation-minimising frame
  // does not turn, so the curl angle advances by 2 pi f times the arc length per knot.
  HairParams p = smallHair(HairStyle::Ball, 10);
  p.bendDegrees = 0;
  p.curlFrequency = 2;
  p.segments = 40;
  for (int i = 0; i < p.strands; ++i) {
    const StrandGeometry g = strandOf(p, i);
    const float step = app::strandTraits(p, i).length / float(p.segments);
    for (int k = 12; k < p.segments; ++k) {  // past the ramp, where the offsets have full size
      const Vec3 a = g.knots[k] - g.centreLine[k], b = g.knots[k + 1] - g.centreLine[k + 1];
      const float cosAngle = shading::dot(a, b) / (p.curlRadius * p.curlRadius);
      REQUIRE(cosAngle == Approx(std::cos(shading::kTwoPi * p.curlFrequency * step)).margin(1e-4));
    }
  }
}

TEST_CASE("strands keep their length and stay out of the sphere", "[hairgen]") {
  for (HairStyle style : {HairStyle::Ball, HairStyle::Scalp}) {
    const HairParams p = smallHair(style, 300);
    for (int i = 0; i < p.strands; ++i) {
      const StrandGeometry g = strandOf(p, i);
      double length = 0;
      for (size_t k = 1; k < g.centreLine.size(); ++k)
        length += shading::length(g.centreLine[k] - g.centreLine[k - 1]);
      // The knots cut the corners of the finer integration steps, and the sphere pushes some
      // steps sideways.
      CHECK(length == Approx(app::strandTraits(p, i).length).epsilon(0.1));
      for (Vec3 k : g.knots)
        REQUIRE(shading::length(k) >= p.radius * (1 - 1e-5f));
    }
  }
}

TEST_CASE("the b-spline passes through the knots and starts at the root", "[hairgen]") {
  const HairParams p = smallHair(HairStyle::Ball, 20);
  std::vector<Vec3> controlPoints;
  for (int i = 0; i < p.strands; ++i) {
    const StrandGeometry g = strandOf(p, i);
    app::interpolatingBSpline(g.knots, controlPoints);
    REQUIRE(controlPoints.size() == static_cast<size_t>(app::controlPointsPerStrand(p)));
    for (int k = 0; k <= p.segments; ++k) {
      const Vec3 d = app::evaluateBSpline(controlPoints, float(k)) - g.knots[k];
      REQUIRE(shading::length(d) < 1e-5f);
    }
    // The curve leaves the root with a non-zero tangent (end CVs are not repeated).
    CHECK(shading::length(controlPoints[2] - controlPoints[0]) > 1e-4f);
  }
}

TEST_CASE("b-spline interpolation of evenly spaced points on a line is the line", "[hairgen]") {
  for (int segments : {1, 2, 3, 8}) {
    std::vector<Vec3> knots;
    for (int k = 0; k <= segments; ++k)
      knots.push_back(Vec3{1, 2, 3} * float(k));
    std::vector<Vec3> controlPoints;
    app::interpolatingBSpline(knots, controlPoints);
    REQUIRE(controlPoints.size() == knots.size() + 2);
    for (size_t j = 0; j < controlPoints.size(); ++j) {
      const Vec3 expected = Vec3{1, 2, 3} * (float(j) - 1);
      REQUIRE(shading::length(controlPoints[j] - expected) < 1e-4f);
    }
  }
}

TEST_CASE("strand colours vary slightly around the base colour", "[hairgen]") {
  const HairParams p = smallHair(HairStyle::Ball, 500);
  std::set<float> reds;
  for (int i = 0; i < p.strands; ++i) {
    const shading::Color c = app::strandTraits(p, i).color;
    for (int ch = 0; ch < 3; ++ch) {
      REQUIRE(c[ch] >= 0.79f * p.color[ch]);
      REQUIRE(c[ch] <= 1.21f * p.color[ch]);
    }
    reds.insert(c.r);
  }
  CHECK(reds.size() > 450u);
}

TEST_CASE("extreme parameters give finite hair", "[hairgen]") {
  HairParams p = smallHair(HairStyle::Scalp, 200);
  p.segments = 1;
  p.gravity = 50;
  p.bendDegrees = 360;
  p.curlRadius = 0.5f;
  p.curlFrequency = 40;
  p.tipWidth = p.rootWidth;
  for (int segments : {1, 3, 200}) {
    p.segments = segments;
    for (HairStyle style : {HairStyle::Ball, HairStyle::Scalp}) {
      p.style = style;
      // parseRib rejects any non-finite number.
      const std::vector<Request> rib = parseRib(ribOf(p, false));
      for (double v : parameter(onlyRequest(rib, "Curves"), 3, "P"))
        REQUIRE(std::isfinite(v));
    }
  }
}

TEST_CASE("one strand and tiny hair are fine", "[hairgen]") {
  HairParams p = smallHair(HairStyle::Ball, 1);
  p.radius = 1e-3f;
  p.length = 1e-3f;
  p.curlRadius = 0;
  const std::vector<Request> rib = parseRib(ribOf(p, false));
  CHECK(numberArray(onlyRequest(rib, "Curves"), 1).size() == 1);
}

TEST_CASE("invalid parameters are rejected with the option's name", "[hairgen]") {
  const HairParams good = HairParams::defaultsFor(HairStyle::Ball);
  CHECK(app::validateHairParams(good).empty());
  CHECK(app::validateHairParams(HairParams::defaultsFor(HairStyle::Scalp)).empty());
  auto problem = [&](auto change) {
    HairParams p = good;
    change(p);
    return app::validateHairParams(p);
  };
  CHECK_THAT(problem([](HairParams& p) { p.strands = 0; }), Catch::Contains("--strands"));
  CHECK_THAT(problem([](HairParams& p) { p.segments = 0; }), Catch::Contains("--segments"));
  CHECK_THAT(problem([](HairParams& p) { p.length = -1; }), Catch::Contains("--length"));
  CHECK_THAT(problem([](HairParams& p) { p.radius = 0; }), Catch::Contains("--radius"));
  CHECK_THAT(problem([](HairParams& p) { p.tipWidth = 0; }), Catch::Contains("--tip-width"));
  CHECK_THAT(problem([](HairParams& p) { p.tipWidth = 2 * p.rootWidth; }),
             Catch::Contains("--root-width"));
  CHECK_THAT(problem([](HairParams& p) { p.curlRadius = -0.1f; }),
             Catch::Contains("--curl-radius"));
  CHECK_THAT(problem([](HairParams& p) { p.gravity = std::numeric_limits<float>::quiet_NaN(); }),
             Catch::Contains("--gravity"));
  CHECK_THAT(problem([](HairParams& p) { p.color.g = 1.5f; }), Catch::Contains("--color"));
  CHECK_THAT(problem([](HairParams& p) { p.length = std::numeric_limits<float>::infinity(); }),
             Catch::Contains("finite"));
}
