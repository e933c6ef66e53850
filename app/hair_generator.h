// Procedural hair for test scenes and benchmarks: strands rooted on a sphere (a hair ball, or the
// upper cap of a head), grown along a centre line that bends and droops, coiled by a helix built
// in the centre line's rotation-minimising frame, and written as one RIB Curves call.
//
// Every strand is generated from its own random stream (seed, strand index), so strands can be
// generated in any order and any number of times: the RIB writer streams P, width and Cs in
// three passes without holding the hair in memory.
//
// Curves are cubic b-splines (Basis "b-spline" 1): the control points are solved for so that the
// curve interpolates the S + 1 generated knots of each strand, and the end condition (zero second
// derivative) makes the curve start exactly at the root and end at the tip with a non-zero
// tangent. Repeating the end CVs three times would also reach the ends but leaves a zero tangent
// there; repeating them twice does not reach them. A strand of S segments has S + 3 control
// points and S + 1 varying values (RiCurves: nonperiodic cubic, step 1).
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "shading/color.h"
#include "shading/vecmath.h"

namespace app {

using shading::Color;
using shading::Vec3;

enum class HairStyle {
  Ball,   // roots over the whole sphere, strands grow outward and bend
  Scalp,  // roots on the cap within kScalpCapDegrees of +y, strands droop under gravity (-y)
};

inline constexpr float kScalpCapDegrees = 70;

struct HairParams {
  HairStyle style = HairStyle::Ball;
  int strands = 2000;
  int segments = 16;  // cubic segments per strand
  uint64_t seed = 0;
  float length = 0.8f;  // centre-line length of a strand before its per-strand jitter
  float radius = 1;     // the sphere the roots lie on, centred at the origin
  float rootWidth = 0.008f, tipWidth = 0.002f;  // diameters, linear taper from root to tip
  float curlRadius = 0.05f;                     // helix radius around the centre line
  float curlFrequency = 3;                      // helix turns per unit of centre-line length
  float gravity = 0;       // droop: radians per strand length that the tip turns toward -y
  float bendDegrees = 90;  // at most this much random bend of the centre line over its length
  Color color{0.55f, 0.36f, 0.2f};  // base colour; each strand's Cs is jittered around it

  // The look of each style: a short curly ball, or long wavy hair hanging from a head.
  static HairParams defaultsFor(HairStyle style);
};

// Why `params` cannot be generated (naming the option at fault), or an empty string.
std::string validateHairParams(const HairParams& params);

// The random choices that define one strand; cheap, so each writing pass recomputes them.
struct StrandTraits {
  Vec3 root;       // on the sphere
  Vec3 direction;  // unit initial growth direction: the normal, jittered
  Vec3 bendAxis;   // unit, perpendicular to `direction`
  float bendRadians = 0;
  float length = 0;
  float curlPhase = 0;  // radians
  Color color;
};

StrandTraits strandTraits(const HairParams& params, int strandIndex);

// One strand sampled at its S + 1 knots, at equal steps of centre-line length from the root.
struct StrandGeometry {
  std::vector<Vec3> centreLine;  // before curling
  std::vector<Vec3> tangents;    // unit tangents of the centre line
  std::vector<Vec3> knots;       // the strand itself: the centre line plus the curl offset
};

// Fills `out` (reusing its storage) with the strand that `traits` describes.
void buildStrand(const HairParams& params, const StrandTraits& traits, StrandGeometry& out);

// How much of the curl radius applies at `t` in [0, 1] along the strand: it grows from 0 at the
// root, which therefore stays on the sphere, to 1 at kCurlRampFraction of the length.
inline constexpr float kCurlRampFraction = 0.15f;
float curlRamp(float t);

// The diameter at each of the S + 1 knots (the same taper for every strand).
std::vector<float> strandWidths(const HairParams& params);

// The S + 3 uniform cubic b-spline control points whose curve passes through the S + 1 `knots`
// in order, at parameter values 0, 1, ..., S, with zero second derivative at both ends.
void interpolatingBSpline(std::span<const Vec3> knots, std::vector<Vec3>& controlPoints);

// The point at `u` in [0, S] on the uniform cubic b-spline with `controlPoints` (S + 3 of them).
Vec3 evaluateBSpline(std::span<const Vec3> controlPoints, float u);

inline int controlPointsPerStrand(const HairParams& params) {
  return params.segments + 3;
}
inline int varyingValuesPerStrand(const HairParams& params) {
  return params.segments + 1;
}

struct RibSceneOptions {
  bool archive = false;       // only the attribute block with the Curves call, for ReadArchive
  bool includeSphere = true;  // full scenes: the sphere the hair grows from, as a matte Sphere
  std::string displayName = "hair.exr";
};

// Streams the hair, or a complete scene around it, as RIB. Returns false if `out` failed.
bool writeHairRib(std::ostream& out, const HairParams& params, const RibSceneOptions& options);

}  // namespace app
