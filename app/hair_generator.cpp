#include "app/hair_generator.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string_view>

#include "shading/frame.h"
#include "shading/rng.h"

namespace app {
namespace {

using shading::cross;
using shading::dot;
using shading::Frame;
using shading::kTwoPi;
using shading::length;
using shading::normalize;
using shading::radians;

// Per-strand variation: enough that no two strands look alike, little enough that the style
// parameters still describe the hair.
constexpr float kDirectionJitterDegrees = 15;  // tilt of the growth direction from the normal
constexpr float kLengthJitter = 0.2f;          // length scaled by 1 +- this
constexpr float kMinBendFraction = 0.3f;       // bend uniform in [this, 1] x bendDegrees
constexpr float kBrightnessJitter = 0.15f;     // Cs scaled by 1 +- this ...
constexpr float kChannelJitter = 0.05f;        // ... and each channel by 1 +- this

// The centre line is integrated in finer steps than the segments it is sampled at, so that the
// shape does not depend much on --segments.
constexpr int kSubstepsPerSegment = 4;

constexpr Vec3 kDown{0, -1, 0};

float lerp(float a, float b, float t) {
  return a + (b - a) * t;
}

// Uniform in [-1, 1).
float signedUnit(shading::Pcg32& rng) {
  return 2 * rng.nextFloat() - 1;
}

// Rodrigues' rotation of `v` by `angle` around the unit `axis`.
Vec3 rotate(Vec3 v, Vec3 axis, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(axis, v) * s + axis * (dot(axis, v) * (1 - c));
}

// The unit vector at `angle` in the plane normal to the unit `axis`.
Vec3 perpendicular(Vec3 axis, float angle) {
  const Frame f = Frame::fromX(axis);
  return f.y * std::cos(angle) + f.z * std::sin(angle);
}

float capCosine(HairStyle style) {
  return style == HairStyle::Scalp ? std::cos(radians(kScalpCapDegrees)) : -1.0f;
}

// Roots on a Fibonacci spiral over the cap (equal areas per strand, so no bald patches or
// clumps), each moved at random within about its own cell so that the spiral does not show.
Vec3 rootNormal(const HairParams& params, int index, shading::Pcg32& rng) {
  const float minCos = capCosine(params.style);
  const float n = static_cast<float>(params.strands);
  const float cosTheta = 1 - (1 - minCos) * (static_cast<float>(index) + 0.5f) / n;
  const float sinTheta = shading::safeSqrt(1 - cosTheta * cosTheta);
  // In double: index times the golden angle loses all its fraction in float for large indices.
  const double goldenAngle = std::numbers::pi * (3 - std::sqrt(5.0));
  const auto phi = static_cast<float>(std::fmod(index * goldenAngle, 2 * std::numbers::pi));
  const Vec3 lattice{sinTheta * std::cos(phi), cosTheta, sinTheta * std::sin(phi)};

  const float cellSize = std::sqrt(kTwoPi * (1 - minCos) / n);
  const float jitterAngle = kTwoPi * rng.nextFloat();
  const float jitterRadius = 0.5f * cellSize * std::sqrt(rng.nextFloat());
  const Vec3 jittered = normalize(lattice + perpendicular(lattice, jitterAngle) * jitterRadius);
  // Scalp roots stay on the cap: a jitter across its rim is dropped.
  return jittered.y >= minCos ? jittered : lattice;
}

Color jitteredColor(Color base, shading::Pcg32& rng) {
  const float brightness = 1 + kBrightnessJitter * signedUnit(rng);
  Color c;
  c.r = base.r * brightness * (1 + kChannelJitter * signedUnit(rng));
  c.g = base.g * brightness * (1 + kChannelJitter * signedUnit(rng));
  c.b = base.b * brightness * (1 + kChannelJitter * signedUnit(rng));
  return {std::clamp(c.r, 0.0f, 1.0f), std::clamp(c.g, 0.0f, 1.0f), std::clamp(c.b, 0.0f, 1.0f)};
}

// How freely the strand bends under gravity at `t`: stiff near the root, limp from about
// halfway (0.94 at t = 0.5), so that strands stand out from the scalp before they hang.
float compliance(float t) {
  const float s = (1 - t) * (1 - t);
  return 1 - s * s;
}

// `direction` turned toward -y by `angle`, without overshooting straight down. A strand
// pointing straight up has no preferred side to fall to; it turns about `fallbackAxis`.
Vec3 droop(Vec3 direction, float angle, Vec3 fallbackAxis) {
  const Vec3 axis = cross(direction, kDown);
  const float sinToDown = length(axis);
  const float cosToDown = dot(direction, kDown);
  if (sinToDown < 1e-6f && cosToDown > 0) return direction;
  const Vec3 unitAxis = sinToDown < 1e-6f ? fallbackAxis : axis / sinToDown;
  return rotate(direction, unitAxis, std::min(angle, std::atan2(sinToDown, cosToDown)));
}

// Marches the centre line from the root, bending and drooping it, and keeps it far enough out
// of the sphere that the curled strand around it does not enter it. Fills `centre` and the
// unit `tangents` at the S + 1 knots.
void growCentreLine(const HairParams& params, const StrandTraits& traits, std::vector<Vec3>& centre,
                    std::vector<Vec3>& tangents) {
  const int steps = params.segments * kSubstepsPerSegment;
  const float dt = 1.0f / static_cast<float>(steps);
  const float stepLength = traits.length * dt;
  centre.assign(1, traits.root);
  tangents.assign(1, traits.direction);
  Vec3 p = traits.root, d = traits.direction;
  for (int step = 1; step <= steps; ++step) {
    const float t = static_cast<float>(step) * dt;
    d = rotate(d, traits.bendAxis, traits.bendRadians * dt);
    d = droop(d, params.gravity * compliance(t - 0.5f * dt) * dt, traits.bendAxis);
    Vec3 next = p + d * stepLength;
    const float clearance =
        params.radius + (params.curlRadius + 0.5f * params.rootWidth) * curlRamp(t);
    if (const float r = length(next); r < clearance) next = next * (clearance / r);
    if (const float moved = length(next - p); moved > 1e-6f * stepLength) d = (next - p) / moved;
    p = next;
    if (step % kSubstepsPerSegment == 0) {
      centre.push_back(p);
      tangents.push_back(d);
    }
  }
}

// The next frame vector of a rotation-minimising frame along a polyline (Wang et al. 2008,
// "Computation of Rotation Minimizing Frames", double reflection): `normal` at `p0` with
// tangent `t0`, carried to `p1` with tangent `t1`.
Vec3 transportNormal(Vec3 p0, Vec3 t0, Vec3 normal, Vec3 p1, Vec3 t1) {
  const Vec3 v1 = p1 - p0;
  const float c1 = dot(v1, v1);
  if (c1 > 0) {
    normal = normal - v1 * (2 / c1 * dot(v1, normal));
    t0 = t0 - v1 * (2 / c1 * dot(v1, t0));
  }
  const Vec3 v2 = t1 - t0;
  const float c2 = dot(v2, v2);
  if (c2 > 0) normal = normal - v2 * (2 / c2 * dot(v2, normal));
  // Remove the rounding drift so the curl radius stays exact.
  return normalize(normal - t1 * dot(normal, t1));
}

float smoothstep(float edge, float x) {
  const float t = std::clamp(x / edge, 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// RIB text goes through a fixed buffer to the stream, numbers formatted in place: the hair of a
// large scene is hundreds of megabytes and is never held as one string.
class RibText {
 public:
  explicit RibText(std::ostream& out) : out_(out) {}

  RibText& text(std::string_view s) {
    if (used_ + s.size() > buffer_.size()) flush();
    if (s.size() > buffer_.size()) {
      out_.write(s.data(), static_cast<std::streamsize>(s.size()));
      return *this;
    }
    s.copy(buffer_.data() + used_, s.size());
    used_ += s.size();
    return *this;
  }

  // Six significant digits, like %.6g: a tenth of a micro-unit at unit scale, far below a hair's
  // width. Negative zero is written as 0.
  RibText& number(float v) {
    if (used_ + kMaxNumberLength > buffer_.size()) flush();
    char* begin = buffer_.data() + used_;
    const auto result = std::to_chars(begin, begin + kMaxNumberLength, v == 0 ? 0.0f : v,
                                      std::chars_format::general, 6);
    used_ += static_cast<size_t>(result.ptr - begin);
    return *this;
  }

  RibText& integer(long long v) {
    if (used_ + kMaxNumberLength > buffer_.size()) flush();
    char* begin = buffer_.data() + used_;
    used_ += static_cast<size_t>(std::to_chars(begin, begin + kMaxNumberLength, v).ptr - begin);
    return *this;
  }

  // A RIB string literal.
  RibText& quoted(std::string_view s) {
    text("\"");
    for (char c : s) {
      if (c == '"' || c == '\\') text("\\");
      text(std::string_view(&c, 1));
    }
    return text("\"");
  }

  // "[a b c]"
  RibText& array(std::span<const float> values) {
    text("[");
    for (size_t i = 0; i < values.size(); ++i) {
      if (i > 0) text(" ");
      number(values[i]);
    }
    return text("]");
  }
  RibText& array(Vec3 v) { return array(std::array{v.x, v.y, v.z}); }
  RibText& array(Color c) { return array(std::array{c.r, c.g, c.b}); }

  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(used_));
    used_ = 0;
  }

 private:
  static constexpr size_t kMaxNumberLength = 32;
  std::ostream& out_;
  std::array<char, 1 << 16> buffer_;
  size_t used_ = 0;
};

// What the camera must see: points along a few hundred strands spread over the roots (the
// Fibonacci order sweeps the whole cap), and the sphere when it is drawn.
struct FramedScene {
  std::vector<Vec3> points;
  float sphereRadius = 0;  // 0: no sphere
};

FramedScene framedScene(const HairParams& params, bool includeSphere) {
  constexpr int kSampledStrands = 256;
  FramedScene scene;
  if (includeSphere) scene.sphereRadius = params.radius;
  const int count = std::min(params.strands, kSampledStrands);
  StrandGeometry strand;
  for (int k = 0; k < count; ++k) {
    const auto index = static_cast<int>(static_cast<int64_t>(k) * params.strands / count);
    buildStrand(params, strandTraits(params, index), strand);
    scene.points.insert(scene.points.end(), strand.knots.begin(), strand.knots.end());
  }
  return scene;
}

// The centre of the scene's bounding box.
Vec3 centreOf(const FramedScene& scene) {
  const float r = scene.sphereRadius;
  Vec3 lo{-r, -r, -r}, hi{r, r, r};
  if (r == 0) lo = hi = scene.points.front();
  for (Vec3 p : scene.points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  return (lo + hi) * 0.5f;
}

// RenderMan's "fov" spans the shorter side of the image.
constexpr int kImageWidth = 1280, kImageHeight = 720;
constexpr float kFovDegrees = 30;

struct CameraAxes {
  Vec3 right, up, forward;  // camera +x, +y, +z (into the screen) in world space
};

// How far back from the target along -forward the eye must be for a ball of `radius` at
// `offset` from the target to lie inside the frustum (a point has radius 0): for each side
// plane, the ball's centre must be at least `radius` inside it.
float distanceToSee(Vec3 offset, float radius, const CameraAxes& axes) {
  const float tanY = std::tan(radians(kFovDegrees) / 2);
  const float tanX = tanY * kImageWidth / kImageHeight;
  const float z = dot(offset, axes.forward);
  const float dx = (std::abs(dot(offset, axes.right)) + radius * std::hypot(1.0f, tanX)) / tanX;
  const float dy = (std::abs(dot(offset, axes.up)) + radius * std::hypot(1.0f, tanY)) / tanY;
  return std::max(dx, dy) - z;
}

// A camera looking at the scene from the front, a little to the right and above, just far
// enough away to see all of it.
void writeCamera(RibText& rib, const FramedScene& scene) {
  const Vec3 target = centreOf(scene);
  CameraAxes axes;
  axes.forward = normalize(Vec3{-0.35f, -0.3f, 1});
  axes.right = normalize(cross(Vec3{0, 1, 0}, axes.forward));
  axes.up = cross(axes.forward, axes.right);
  float distance = scene.sphereRadius > 0 ? distanceToSee(-target, scene.sphereRadius, axes) : 0;
  for (Vec3 p : scene.points)
    distance = std::max(distance, distanceToSee(p - target, 0, axes));
  // A margin for the strands that were not sampled and for the widths.
  const Vec3 eye = target - axes.forward * (1.05f * distance);
  // World to camera with row vectors: the camera axes are the columns, the eye moves to 0.
  const auto [r, u, f] = axes;
  const std::array<float, 16> m{
      r.x,          u.x,          f.x,          0,  //
      r.y,          u.y,          f.y,          0,  //
      r.z,          u.z,          f.z,          0,  //
      -dot(eye, r), -dot(eye, u), -dot(eye, f), 1,
  };
  rib.text("Transform ").array(m).text("\n");
}

void writeLights(RibText& rib) {
  rib.text(
      "LightSource \"envlight\" 1 \"float intensity\" [0.3] \"color lightcolor\" [0.8 0.9 1]\n"
      "# Key from the upper left of the camera, rim from behind.\n"
      "LightSource \"distantlight\" 2 \"point from\" [-1 1.4 -1.2] \"point to\" [0 0 0]"
      " \"float intensity\" [2.5] \"color lightcolor\" [1 0.96 0.9]\n"
      "LightSource \"distantlight\" 3 \"point from\" [1.2 1 1.5] \"point to\" [0 0 0]"
      " \"float intensity\" [1.5]\n");
}

void writeSphere(RibText& rib, float radius) {
  rib.text("AttributeBegin\n  Color [0.35 0.28 0.24]\n  Surface \"matte\" \"float Kd\" [0.8]\n")
      .text("  Sphere ")
      .number(radius)
      .text(" ")
      .number(-radius)
      .text(" ")
      .number(radius)
      .text(" 360\nAttributeEnd\n");
}

// The model is not energy conserving (its albedo is several times 1 at unit intensities), so
// the lobes are turned down to a believable brightness; Ctt and Ctrt follow each strand's Cs.
void writeHairMaterial(RibText& rib) {
  rib.text(
      "  Surface \"hair\" \"float Ir\" [0.35] \"float alphaR\" [-6] \"float betaR\" [6]"
      " \"float Itt\" [0.8] \"float Itrt\" [0.5] \"float Ig\" [1.5] \"float Kd\" [0.15]\n");
}

void writeParameterComment(RibText& rib, const HairParams& p) {
  rib.text("# hairgen: style ")
      .text(p.style == HairStyle::Scalp ? "scalp" : "ball")
      .text(", ")
      .integer(p.strands)
      .text(" strands x ")
      .integer(p.segments)
      .text(" segments, seed ")
      .integer(static_cast<long long>(p.seed))
      .text("\n#   length ")
      .number(p.length)
      .text(", radius ")
      .number(p.radius)
      .text(", width ")
      .number(p.rootWidth)
      .text(" to ")
      .number(p.tipWidth)
      .text(", curl radius ")
      .number(p.curlRadius)
      .text(" frequency ")
      .number(p.curlFrequency)
      .text(", gravity ")
      .number(p.gravity)
      .text(", bend ")
      .number(p.bendDegrees)
      .text(", color ")
      .array(p.color)
      .text("\n");
}

// The archive: Basis and one Curves call in an attribute block. P, width and Cs are written in
// three passes over the strands, regenerating each strand's traits (and, for P, its shape).
void writeCurves(RibText& rib, const HairParams& params) {
  rib.text("AttributeBegin\n  Basis \"b-spline\" 1 \"b-spline\" 1\n  Curves \"cubic\" [");
  for (int i = 0; i < params.strands; ++i) {
    rib.text(i % 32 == 0 ? "\n    " : " ").integer(controlPointsPerStrand(params));
  }
  rib.text("\n  ] \"nonperiodic\"\n  \"P\" [\n");
  StrandGeometry strand;
  std::vector<Vec3> controlPoints;
  for (int i = 0; i < params.strands; ++i) {
    buildStrand(params, strandTraits(params, i), strand);
    interpolatingBSpline(strand.knots, controlPoints);
    rib.text("   ");
    for (Vec3 p : controlPoints)
      rib.text(" ").number(p.x).text(" ").number(p.y).text(" ").number(p.z);
    rib.text("\n");
  }
  rib.text("  ]\n  \"width\" [\n");
  const std::vector<float> widths = strandWidths(params);
  for (int i = 0; i < params.strands; ++i) {
    rib.text("   ");
    for (float w : widths)
      rib.text(" ").number(w);
    rib.text("\n");
  }
  rib.text("  ]\n  \"uniform color Cs\" [");
  for (int i = 0; i < params.strands; ++i) {
    const Color c = strandTraits(params, i).color;
    rib.text(i % 8 == 0 ? "\n    " : "  ").number(c.r).text(" ").number(c.g).text(" ").number(c.b);
  }
  rib.text("\n  ]\nAttributeEnd\n");
}

}  // namespace

HairParams HairParams::defaultsFor(HairStyle style) {
  HairParams p;
  p.style = style;
  if (style == HairStyle::Scalp) {
    p.strands = 5000;
    p.length = 1.6f;
    p.rootWidth = 0.005f;
    p.tipWidth = 0.001f;
    p.curlRadius = 0.03f;
    p.curlFrequency = 1.2f;
    p.gravity = 8;
    p.bendDegrees = 20;
    p.color = {0.3f, 0.17f, 0.09f};
  }
  return p;
}

std::string validateHairParams(const HairParams& p) {
  if (p.strands < 1 || p.strands > 10'000'000) return "--strands must be in [1, 10000000]";
  if (p.segments < 1 || p.segments > 1000) return "--segments must be in [1, 1000]";
  if (!(p.length > 0)) return "--length must be positive";
  if (!(p.radius > 0)) return "--radius must be positive";
  if (!(p.tipWidth > 0)) return "--tip-width must be positive";
  if (!(p.rootWidth >= p.tipWidth)) return "--root-width must be at least --tip-width (a taper)";
  if (!(p.curlRadius >= 0)) return "--curl-radius must not be negative";
  if (!(p.curlFrequency >= 0)) return "--curl-frequency must not be negative";
  if (!(p.gravity >= 0)) return "--gravity must not be negative";
  if (!(p.bendDegrees >= 0 && p.bendDegrees <= 360)) return "--bend must be in [0, 360] degrees";
  for (int i = 0; i < 3; ++i) {
    if (!(p.color[i] >= 0 && p.color[i] <= 1)) return "--color components must be in [0, 1]";
  }
  const std::array values{p.length,     p.radius,        p.rootWidth, p.tipWidth,
                          p.curlRadius, p.curlFrequency, p.gravity};
  for (float v : values) {
    if (!std::isfinite(v)) return "every length, width and rate must be finite";
  }
  return {};
}

StrandTraits strandTraits(const HairParams& params, int strandIndex) {
  const auto index = static_cast<uint64_t>(strandIndex);
  shading::Pcg32 rng(index, shading::mixBits(shading::mixBits(params.seed) + index));
  StrandTraits s;
  const Vec3 normal = rootNormal(params, strandIndex, rng);
  s.root = normal * params.radius;
  const float tilt = radians(kDirectionJitterDegrees) * rng.nextFloat();
  const Vec3 side = perpendicular(normal, kTwoPi * rng.nextFloat());
  s.direction = normalize(normal * std::cos(tilt) + side * std::sin(tilt));
  s.bendAxis = perpendicular(s.direction, kTwoPi * rng.nextFloat());
  s.bendRadians = radians(params.bendDegrees) * lerp(kMinBendFraction, 1, rng.nextFloat());
  s.length = params.length * (1 + kLengthJitter * signedUnit(rng));
  s.curlPhase = kTwoPi * rng.nextFloat();
  s.color = jitteredColor(params.color, rng);
  return s;
}

float curlRamp(float t) {
  return smoothstep(kCurlRampFraction, t);
}

void buildStrand(const HairParams& params, const StrandTraits& traits, StrandGeometry& out) {
  growCentreLine(params, traits, out.centreLine, out.tangents);
  const std::vector<Vec3>& tangents = out.tangents;
  const int segments = params.segments;
  out.knots.resize(out.centreLine.size());
  Vec3 normal = Frame::fromX(tangents[0]).y;
  for (int k = 0; k <= segments; ++k) {
    if (k > 0) {
      normal = transportNormal(out.centreLine[k - 1], tangents[k - 1], normal, out.centreLine[k],
                               tangents[k]);
    }
    const Vec3 binormal = cross(tangents[k], normal);
    const float t = static_cast<float>(k) / static_cast<float>(segments);
    const float angle = kTwoPi * params.curlFrequency * traits.length * t + traits.curlPhase;
    const float radius = params.curlRadius * curlRamp(t);
    out.knots[k] =
        out.centreLine[k] + (normal * std::cos(angle) + binormal * std::sin(angle)) * radius;
  }
}

std::vector<float> strandWidths(const HairParams& params) {
  std::vector<float> widths(static_cast<size_t>(varyingValuesPerStrand(params)));
  for (int k = 0; k <= params.segments; ++k) {
    widths[k] = lerp(params.rootWidth, params.tipWidth,
                     static_cast<float>(k) / static_cast<float>(params.segments));
  }
  return widths;
}

// With D_i the control point shaping knot i (D_{-1} .. D_{S+1}), knot i is
// (D_{i-1} + 4 D_i + D_{i+1}) / 6 and the second derivative there D_{i-1} - 2 D_i + D_{i+1}.
// Zero second derivative at the ends gives D_0 = Q_0, D_S = Q_S and the mirrored outer points;
// the interior is a diagonally dominant tridiagonal system, solved by the Thomas algorithm.
void interpolatingBSpline(std::span<const Vec3> knots, std::vector<Vec3>& controlPoints) {
  const size_t s = knots.size() - 1;
  controlPoints.resize(s + 3);
  Vec3* d = controlPoints.data() + 1;  // d[i] = D_i, i in [-1, S + 1]
  d[0] = knots[0];
  d[s] = knots[s];
  // Forward sweep over the unknowns D_1 .. D_{S-1}: d[i] holds the reduced right-hand side.
  std::vector<float> upper(s + 1);
  for (size_t i = 1; i < s; ++i) {
    Vec3 rhs = knots[i] * 6;
    if (i == 1) rhs = rhs - knots[0];
    if (i == s - 1) rhs = rhs - knots[s];
    const float pivot = 4 - (i > 1 ? upper[i - 1] : 0);
    upper[i] = 1 / pivot;
    d[i] = (rhs - (i > 1 ? d[i - 1] : Vec3{})) / pivot;
  }
  for (size_t i = s - 1; i-- > 1;)
    d[i] = d[i] - d[i + 1] * upper[i];
  d[-1] = d[0] * 2 - d[1];
  d[s + 1] = d[s] * 2 - d[s - 1];
}

Vec3 evaluateBSpline(std::span<const Vec3> controlPoints, float u) {
  const int segments = static_cast<int>(controlPoints.size()) - 3;
  const int j = std::clamp(static_cast<int>(std::floor(u)), 0, segments - 1);
  const float t = u - static_cast<float>(j), t2 = t * t, t3 = t2 * t;
  const float b0 = (1 - t) * (1 - t) * (1 - t) / 6;
  const float b1 = (3 * t3 - 6 * t2 + 4) / 6;
  const float b2 = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
  const float b3 = t3 / 6;
  return controlPoints[j] * b0 + controlPoints[j + 1] * b1 + controlPoints[j + 2] * b2 +
         controlPoints[j + 3] * b3;
}

bool writeHairRib(std::ostream& out, const HairParams& params, const RibSceneOptions& options) {
  RibText rib(out);
  if (options.archive) {
    rib.text("##RenderMan RIB-Structure 1.1 Entity\n");
    writeParameterComment(rib, params);
    writeCurves(rib, params);
    rib.flush();
    return static_cast<bool>(out.flush());
  }
  rib.text("##RenderMan RIB\n");
  writeParameterComment(rib, params);
  rib.text("version 3.04\n")
      .text("Format ")
      .integer(kImageWidth)
      .text(" ")
      .integer(kImageHeight)
      .text(" 1\nPixelSamples 4 4\nPixelFilter \"gaussian\" 2 2\nShadingRate 1\n")
      .text("Display ")
      .quoted(options.displayName)
      .text(" \"file\" \"rgba\"\nProjection \"perspective\" \"fov\" [")
      .number(kFovDegrees)
      .text("]\n");
  writeCamera(rib, framedScene(params, options.includeSphere));
  rib.text("WorldBegin\n");
  writeLights(rib);
  if (options.includeSphere) writeSphere(rib, params.radius);
  rib.text("AttributeBegin\n");
  writeHairMaterial(rib);
  writeCurves(rib, params);
  rib.text("AttributeEnd\nWorldEnd\n");
  rib.flush();
  return static_cast<bool>(out.flush());
}

}  // namespace app
