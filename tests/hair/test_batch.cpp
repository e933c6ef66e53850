// Amortised against non-amortised evaluation: the grid overload of prepare() equals per-point
// prepare(); a prepared point evaluates like the reference computed from scratch for every sample
// (from the raw parameters, the view and the strand id); the batch eval/sample overloads equal the
// single-direction ones bit for bit.
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>

#include "hair_test_support.h"
#include "shading/rng.h"
#include "test_tally.h"

using namespace hairtest;
namespace ref = hairref;

namespace {

bool same(float a, float b) {
  return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
}
bool same(Color a, Color b) {
  return same(a.r, b.r) && same(a.g, b.g) && same(a.b, b.b);
}
bool same(Vec3 a, Vec3 b) {
  return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}
bool same(hair::LongitudinalRange a, hair::LongitudinalRange b) {
  return same(a.b, b.b) && same(a.range, b.range);
}
template <class T, size_t N>
bool same(const std::array<T, N>& a, const std::array<T, N>& b) {
  for (size_t i = 0; i < N; ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}
bool same(const HairPoint& a, const HairPoint& b) {
  return same(a.thetaO, b.thetaO) && same(a.sinThetaO, b.sinThetaO) &&
         same(a.cosThetaO, b.cosThetaO) && same(a.phiO, b.phiO) && same(a.color, b.color) &&
         same(a.lobePdf, b.lobePdf) && same(a.lobeCdf, b.lobeCdf) &&
         same(a.longitudinal, b.longitudinal) && same(a.phiG, b.phiG) &&
         same(a.glintAzimuth, b.glintAzimuth);
}
bool same(const hair::HairBsdfSample& a, const hair::HairBsdfSample& b) {
  return same(a.wi, b.wi) && same(a.f, b.f) && same(a.pdf, b.pdf) && same(a.weight, b.weight) &&
         a.lobe == b.lobe;
}

// A grid of shading points as a dicer would produce: varying views, colours and strands.
struct Grid {
  std::vector<Vec3> wo;
  std::vector<Color> cs;
  std::vector<uint32_t> strand;
};
Grid makeGrid(int n, uint64_t seed) {
  shading::Pcg32 rng(seed, 2);
  Grid g;
  for (int i = 0; i < n; ++i) {
    g.wo.push_back(
        hair::fibreDirection(3.1f * rng.nextFloat() - 1.55f, 7 * rng.nextFloat() - 3.5f));
    g.cs.push_back({rng.nextFloat(), rng.nextFloat(), rng.nextFloat()});
    g.strand.push_back(i % 7 == 0 ? 12345u : rng.nextUint());  // some points share a strand
  }
  return g;
}

}  // namespace

TEST_CASE("grid prepare equals per-point prepare", "[hair][batch]") {
  const Grid g = makeGrid(1000, 1);
  for (const MaterialCase& mc : materialFamily()) {
    for (auto sampling : {shading::BsdfSampling::Importance, shading::BsdfSampling::Uniform}) {
      const HairBsdf bsdf(mc.params, sampling);
      std::vector<HairPoint> points(g.wo.size());
      bsdf.prepare(g.wo, g.cs, g.strand, points);
      int mismatches = 0;
      for (size_t i = 0; i < points.size(); ++i)
        mismatches += !same(points[i], bsdf.prepare(g.wo[i], g.cs[i], g.strand[i]));
      INFO(mc.name);
      CHECK(mismatches == 0);
    }
  }
}

TEST_CASE("prepared points evaluate like the reference computed from scratch", "[hair][batch]") {
  // The reference takes the glint position from the strand id alone (phiG + phiGjitter (2h - 1),
  // h = hashToUnitFloat(id)), not from the point. Directions stay within 89 degrees of the
  // normal plane (away from the pole clamp); tolerances as in test_reference.cpp.
  shading::Pcg32 rng(33, 3);
  const Grid g = makeGrid(300, 2);
  Tally t;
  for (const MaterialCase& mc : materialFamily()) {
    const HairBsdf bsdf(mc.params);
    std::vector<HairPoint> points(g.wo.size());
    bsdf.prepare(g.wo, g.cs, g.strand, points);
    for (size_t i = 0; i < points.size(); ++i) {
      if (std::abs(ref::thetaOf(g.wo[i])) > ref::radians(89)) continue;
      const ref::Material m =
          ref::resolve(mc.params, g.cs[i], ref::strandPhiGDegrees(mc.params, g.strand[i]));
      for (int n = 0; n < 40; ++n) {
        const Vec3 wi = hair::fibreDirection(float(ref::radians(178 * rng.nextFloat() - 89)),
                                             7 * rng.nextFloat() - 3.5f);
        const ref::Angles a = ref::anglesOf(g.wo[i], wi);
        const std::vector<double> want = referenceValues(m, a);
        const std::vector<double> tol = referenceTolerance(m, a, want);
        const shading::BsdfValue v = bsdf.eval(points[i], wi);
        const double got[4] = {v.f.r, v.f.g, v.f.b, v.pdf};
        for (int k = 0; k < 4; ++k)
          t.check(std::abs(got[k] - want[k]) <= tol[k], [&] {
            return str(mc.name, " point ", i, " value ", k, " (f.r f.g f.b pdf): ", got[k],
                       ", reference ", want[k]);
          });
        // And the amortised point equals one prepared for this sample alone.
        const HairPoint fresh = bsdf.prepare(g.wo[i], g.cs[i], g.strand[i]);
        const shading::BsdfValue w = bsdf.eval(fresh, wi);
        t.check(same(v.f, w.f) && same(v.pdf, w.pdf),
                [&] { return str(mc.name, " point ", i, ": amortised eval differs"); });
      }
    }
  }
  CHECK_TALLY(t);
}

TEST_CASE("batch eval and sample equal the single versions", "[hair][batch]") {
  shading::Pcg32 rng(44, 4);
  const Grid g = makeGrid(64, 3);
  for (const MaterialCase& mc : materialFamily()) {
    for (auto sampling : {shading::BsdfSampling::Importance, shading::BsdfSampling::Uniform}) {
      const HairBsdf bsdf(mc.params, sampling);
      int mismatches = 0;
      for (size_t i = 0; i < g.wo.size(); ++i) {
        const HairPoint p = bsdf.prepare(g.wo[i], g.cs[i], g.strand[i]);
        constexpr int kN = 97;  // not a multiple of any SIMD width
        std::vector<Vec3> wi(kN);
        std::vector<float> uLobe(kN);
        std::vector<Vec2> u(kN);
        for (int n = 0; n < kN; ++n) {
          wi[n] = hair::fibreDirection(3.2f * rng.nextFloat() - 1.6f, 7 * rng.nextFloat());
          uLobe[n] = rng.nextFloat();
          u[n] = {rng.nextFloat(), rng.nextFloat()};
        }
        std::vector<Color> f(kN);
        std::vector<float> pdf(kN);
        std::vector<hair::HairBsdfSample> samples(kN);
        bsdf.eval(p, wi, f, pdf);
        bsdf.sample(p, uLobe, u, samples);
        for (int n = 0; n < kN; ++n) {
          const shading::BsdfValue v = bsdf.eval(p, wi[n]);
          mismatches += !same(f[n], v.f) || !same(pdf[n], v.pdf);
          mismatches += !same(samples[n], bsdf.sample(p, uLobe[n], u[n]));
        }
      }
      INFO(mc.name);
      CHECK(mismatches == 0);
    }
  }
}
