#include "app/lobe_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>
#include <vector>

#include "app/canvas.h"
#include "shading/vecmath.h"

namespace app {
namespace {

using hair::HairBsdf;
using hair::HairLobe;
using hair::HairPoint;
using shading::Color;
using shading::Vec3;

constexpr int kLobes = hair::kHairLobeCount;
constexpr int kR = 0, kTT = 1, kTRT = 2, kG = 3, kD = 4;
constexpr int kDecades = 5;  // of the vertical axis: a lobe's core and the tails that matter

// Display-referred colours for a dark background, as look-development tools use.
constexpr Rgb kBackground{0.105f, 0.11f, 0.12f};
constexpr Rgb kPlotArea{0.065f, 0.07f, 0.075f};
constexpr Rgb kMajorGrid{0.24f, 0.25f, 0.27f};
constexpr Rgb kMinorGrid{0.14f, 0.145f, 0.155f};
constexpr Rgb kFrame{0.45f, 0.46f, 0.48f};
constexpr Rgb kText{0.9f, 0.9f, 0.9f};
constexpr Rgb kDimText{0.6f, 0.61f, 0.63f};
constexpr Rgb kTotalColor{1, 1, 1};
constexpr std::array<Rgb, kLobes> kLobeColor{{
    {1.0f, 0.58f, 0.2f},    // R: orange
    {0.3f, 0.62f, 1.0f},    // TT: blue
    {0.36f, 0.86f, 0.42f},  // TRT: green
    {0.95f, 0.4f, 0.88f},   // G: magenta
    {0.82f, 0.76f, 0.5f},   // D: sand
}};
constexpr std::array<std::string_view, kLobes> kLobeTitle{"primary", "transmission", "secondary",
                                                          "glint", "diffuse"};

// Text sizes in pixels.
constexpr int kTitleSize = 22, kLabelSize = 15, kTickSize = 13, kNoteSize = 13;

// ---- numbers as the chart prints them --------------------------------------------------------

// All text is ASCII: OpenImageIO 2.4's render_text decodes UTF-8 wrongly (a multi-byte character
// keeps only the low six bits of its last byte, OIIO issue #3933), so Greek letters and the degree
// sign cannot be drawn. Labels use the names of the CSV columns and RIB parameters instead
// (theta_i, betaR), which are the names an artist types anyway.
std::string number(double v) {
  if (v == 0) v = 0;  // prints -0 as 0
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

// 10^k as "0.01" ... "1000" where that is short, "1e-3" beyond.
std::string decadeLabel(int k) {
  if (k >= -2 && k <= 3) return number(std::pow(10.0, k));
  return "1e" + std::to_string(k);
}

// ---- the data: per-lobe luminance along a one-parameter family of incident directions --------

struct Slice {
  std::vector<float> x;  // the abscissa, degrees
  std::array<std::vector<float>, kLobes> lobe;
  std::vector<float> total;
};

// Samples at the centres of `n` equal cells of [x0, x1], which keeps away from theta_i = +-90
// degrees: there the azimuth, and with it the BSDF, is undefined.
Slice sampleSlice(const HairBsdf& bsdf, const HairPoint& point, float x0, float x1, int n,
                  const std::function<Vec3(float)>& incident) {
  Slice s;
  for (int k = 0; k < n; ++k) {
    const float x = x0 + (k + 0.5f) * (x1 - x0) / n;
    const hair::HairLobeValues v = bsdf.lobes(point, incident(x));
    s.x.push_back(x);
    float total = 0;
    for (int l = 0; l < kLobes; ++l) {
      s.lobe[l].push_back(shading::luminance(v.f[l]));
      total += s.lobe[l].back();
    }
    s.total.push_back(total);
  }
  return s;
}

// Against theta_i at a fixed relative azimuth phi = phi_o - phi_i (degrees).
Slice longitudinalSlice(const HairBsdf& bsdf, const HairPoint& point, float phiO, float phi) {
  return sampleSlice(bsdf, point, -90, 90, 720, [&](float thetaI) {
    return hair::fibreDirection(shading::radians(thetaI), shading::radians(phiO - phi));
  });
}

// Against the relative azimuth at a fixed theta_i (degrees).
Slice azimuthalSlice(const HairBsdf& bsdf, const HairPoint& point, float phiO, float thetaI) {
  return sampleSlice(bsdf, point, -180, 180, 1440, [&](float phi) {
    return hair::fibreDirection(shading::radians(thetaI), shading::radians(phiO - phi));
  });
}

float maxOf(const std::vector<float>& values) {
  return values.empty() ? 0 : *std::max_element(values.begin(), values.end());
}

// ---- one panel: a plot area with a linear horizontal and a logarithmic vertical axis ---------

struct Panel {
  Rect area;
  float x0, x1;        // degrees
  float logLo, logHi;  // log10 of the vertical range
  float xTickStep;     // degrees between labelled ticks

  float px(float x) const { return area.x0 + (x - x0) / (x1 - x0) * area.width(); }
  float py(float value) const {
    // Zero and tiny values go just below the area, where the clip cuts the line off.
    const float below = area.y1 + 4;
    if (!(value > 0)) return below;
    const float t = (std::log10(value) - logLo) / (logHi - logLo);
    return std::min(below, area.y1 - t * area.height());
  }
};

// A coordinate moved to the nearest pixel centre, so that a 1-pixel line is one crisp pixel.
float crisp(float v) {
  return std::floor(v) + 0.5f;
}

void drawGrid(Canvas& canvas, const Panel& p) {
  canvas.fillRect(p.area, kPlotArea);
  const Stroke minor{kMinorGrid, 1};
  const Stroke major{kMajorGrid, 1};
  for (int k = std::lround(p.logLo); k < std::lround(p.logHi); ++k) {
    for (int m = 2; m <= 9; ++m) {
      const float y = crisp(p.py(m * std::pow(10.0f, float(k))));
      canvas.strokeLine({p.area.x0, y}, {p.area.x1, y}, minor, p.area);
    }
  }
  for (int k = std::lround(p.logLo); k <= std::lround(p.logHi); ++k) {
    const float y = crisp(p.py(std::pow(10.0f, float(k))));
    canvas.strokeLine({p.area.x0, y}, {p.area.x1, y}, major, p.area);
  }
  for (float x = p.x0; x <= p.x1 + 1e-3f; x += p.xTickStep)
    canvas.strokeLine({crisp(p.px(x)), p.area.y0}, {crisp(p.px(x)), p.area.y1}, major, p.area);
}

void drawAxes(Canvas& canvas, const Panel& p, std::string_view xTitle, std::string_view yTitle) {
  const Rect a = p.area;
  const Rect everywhere{0, 0, float(canvas.width()), float(canvas.height())};
  const Stroke frame{kFrame, 1};
  const float l = crisp(a.x0), r = crisp(a.x1 - 1), t = crisp(a.y0), b = crisp(a.y1 - 1);
  const Point2 box[5] = {{l, t}, {r, t}, {r, b}, {l, b}, {l, t}};
  canvas.strokePolyline(box, frame, everywhere);

  for (float x = p.x0; x <= p.x1 + 1e-3f; x += p.xTickStep) {
    canvas.strokeLine({crisp(p.px(x)), a.y1}, {crisp(p.px(x)), a.y1 + 5}, frame, everywhere);
    canvas.text({p.px(x), a.y1 + 9}, number(x), kTickSize, kText, HAlign::Center, VAlign::Top);
  }
  for (int k = std::lround(p.logLo); k <= std::lround(p.logHi); ++k) {
    const float y = crisp(p.py(std::pow(10.0f, float(k))));
    canvas.strokeLine({a.x0 - 5, y}, {a.x0, y}, frame, everywhere);
    canvas.text({a.x0 - 9, y}, decadeLabel(k), kTickSize, kText, HAlign::Right, VAlign::Center);
  }
  canvas.text({0.5f * (a.x0 + a.x1), a.y1 + 40}, xTitle, kLabelSize, kText, HAlign::Center,
              VAlign::Top);
  canvas.verticalText({a.x0 - 62, 0.5f * (a.y0 + a.y1)}, yTitle, kLabelSize, kText);
}

// A vertical reference line (the mirror direction, the glint azimuths) with a small label.
void drawMarker(Canvas& canvas, const Panel& p, float x, std::string_view label) {
  if (x < p.x0 || x > p.x1) return;
  const Stroke dotted{kDimText, 1, 0.8f, 3, 4};
  canvas.strokeLine({crisp(p.px(x)), p.area.y0}, {crisp(p.px(x)), p.area.y1}, dotted, p.area);
  // The label goes on the side of the line where it fits inside the panel.
  const bool fitsRight = p.px(x) + 8 + canvas.textWidth(label, kNoteSize) < p.area.x1;
  canvas.text({p.px(x) + (fitsRight ? 4.0f : -4.0f), p.area.y0 + 6}, label, kNoteSize, kDimText,
              fitsRight ? HAlign::Left : HAlign::Right, VAlign::Top);
}

void drawCurve(Canvas& canvas, const Panel& p, const std::vector<float>& x,
               const std::vector<float>& y, const Stroke& style) {
  std::vector<Point2> points;
  points.reserve(x.size());
  for (size_t k = 0; k < x.size(); ++k)
    points.push_back({p.px(x[k]), p.py(y[k])});
  canvas.strokePolyline(points, style, p.area);
}

Stroke lobeStroke(int lobe) {
  return {kLobeColor[lobe], 2.2f};
}
const Stroke kTotalStroke{kTotalColor, 2.0f};
const Stroke kTotalDashed{kTotalColor, 2.0f, 1, 9, 6};

// ---- the chart -------------------------------------------------------------------------------

// The lobes a material shows: all but the diffuse one unless Kd > 0.
bool lobeShown(const HairBsdf& bsdf, int lobe) {
  return lobe != kD || bsdf.parameters().Kd > 0;
}

// A lobe colour (intensity times colour, linear) as a swatch: brightest component at 1,
// sRGB-encoded.
Rgb swatchColor(Color c) {
  const float m = c.maxComponent();
  if (!(m > 0)) return {0, 0, 0};
  const auto encode = [](float v) {
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
  };
  return {encode(c.r / m), encode(c.g / m), encode(c.b / m)};
}

// The material as the RIB parameters that set it (angles in degrees), lobe by lobe.
std::string parameterSummary(const HairBsdf& bsdf, const HairPoint& point) {
  const hair::HairParameters& m = bsdf.parameters();
  const std::string gap = "     ";
  return "R:  Ir " + number(m.Ir) + "  alphaR " + number(m.alphaR) + "  betaR " + number(m.betaR) +
         gap + "TT:  Itt " + number(m.Itt) + "  alphaTT " + number(m.resolvedAlphaTT()) +
         "  betaTT " + number(m.resolvedBetaTT()) + "  gammaTT " + number(m.gammaTT) + gap +
         "TRT:  Itrt " + number(m.Itrt) + "  alphaTRT " + number(m.resolvedAlphaTRT()) +
         "  betaTRT " + number(m.resolvedBetaTRT()) + gap + "G:  Ig " + number(m.Ig) + "  gammaG " +
         number(m.gammaG) + "  phiG " + number(m.phiG) + " +- " + number(m.phiGjitter) +
         " (this strand " + number(shading::degrees(point.phiG)) + ")" + gap + "Kd " +
         number(m.Kd) + gap + (m.lobeShape == hair::LobeShape::Gaussian ? "gaussian" : "cauchy") +
         " lobes";
}

void drawTitle(Canvas& canvas, const HairBsdf& bsdf, const HairPoint& point,
               const LobePlotSettings& s) {
  const std::string gap = "      ";
  const std::string title = "Surface \"hair\"" + gap + "theta_o = " + number(s.thetaO) + gap +
                            "phi_o = " + number(s.phiO) + gap + "strand " +
                            std::to_string(s.strandId) + gap + "Cs (" + number(s.cs.r) + ", " +
                            number(s.cs.g) + ", " + number(s.cs.b) + ")" + gap +
                            "angles in degrees";
  canvas.text({40, 38}, title, kTitleSize, kText);
  canvas.text({40, 64}, parameterSummary(bsdf, point), kNoteSize, kDimText);
}

// One row: a line sample, the lobe's name and a swatch of its colour for each lobe, then the
// total and what the curves show.
void drawLegend(Canvas& canvas, const HairBsdf& bsdf, const HairPoint& point, float y) {
  float x = 40;
  const Rect everywhere{0, 0, float(canvas.width()), float(canvas.height())};
  for (int l = 0; l < kLobes; ++l) {
    if (!lobeShown(bsdf, l)) continue;
    canvas.strokeLine({x, y}, {x + 26, y}, lobeStroke(l), everywhere);
    x += 34;
    const std::string name =
        std::string(hair::lobeName(HairLobe(l))) + " " + std::string(kLobeTitle[l]);
    canvas.text({x, y}, name, kLabelSize, kText, HAlign::Left, VAlign::Center);
    x += canvas.textWidth(name, kLabelSize) + 8;
    canvas.fillRect({x, y - 6, x + 12, y + 6}, swatchColor(point.color[l]));
    x += 36;
  }
  canvas.strokeLine({x, y}, {x + 26, y}, kTotalStroke, everywhere);
  x += 34;
  canvas.text({x, y}, "total S", kLabelSize, kText, HAlign::Left, VAlign::Center);
  canvas.text({float(canvas.width()) - 40, y},
              "S: the BSDF without cosine, 1/cos^2(theta_d) included;   swatch: lobe colour",
              kNoteSize, kDimText, HAlign::Right, VAlign::Center);
}

}  // namespace

OIIO::ImageBuf drawLobePlot(const HairBsdf& bsdf, const LobePlotSettings& s) {
  const Vec3 wo = hair::fibreDirection(shading::radians(s.thetaO), shading::radians(s.phiO));
  const HairPoint point = bsdf.prepare(wo, s.cs, s.strandId);
  const float phiG = shading::degrees(point.phiG);

  // (a) each lobe at the azimuth where it peaks; the total at back and forward scattering.
  const Slice back = longitudinalSlice(bsdf, point, s.phiO, 0);
  const Slice forward = longitudinalSlice(bsdf, point, s.phiO, 180);
  const Slice glint = longitudinalSlice(bsdf, point, s.phiO, phiG);
  // (b) on the specular cone, where the longitudinal lobes are near their peaks.
  const Slice cone = azimuthalSlice(bsdf, point, s.phiO, -s.thetaO);

  const float peak =
      std::max({maxOf(back.total), maxOf(forward.total), maxOf(cone.total), maxOf(glint.lobe[kG])});
  const float logHi = peak > 0 ? std::ceil(std::log10(peak * 1.05f)) : 0;
  const float logLo = logHi - kDecades;

  Canvas canvas(s.width, s.height, kBackground, s.fontPath);
  const float top = 168, bottom = s.height - 78.0f;
  const float mid = 0.5f * s.width;
  const Panel longitudinal{{110, top, mid - 40, bottom}, -90, 90, logLo, logHi, 30};
  const Panel azimuthal{{mid + 90, top, s.width - 40.0f, bottom}, -180, 180, logLo, logHi, 45};

  drawTitle(canvas, bsdf, point, s);
  drawLegend(canvas, bsdf, point, 100);
  const std::string yTitle = "luminance (Rec. 709) of S(wi, wo)   [1/sr]";

  drawGrid(canvas, longitudinal);
  drawMarker(canvas, longitudinal, -s.thetaO, "mirror: -theta_o");
  if (lobeShown(bsdf, kD)) drawCurve(canvas, longitudinal, back.x, back.lobe[kD], lobeStroke(kD));
  drawCurve(canvas, longitudinal, forward.x, forward.lobe[kTT], lobeStroke(kTT));
  drawCurve(canvas, longitudinal, back.x, back.lobe[kTRT], lobeStroke(kTRT));
  drawCurve(canvas, longitudinal, glint.x, glint.lobe[kG], lobeStroke(kG));
  drawCurve(canvas, longitudinal, back.x, back.lobe[kR], lobeStroke(kR));
  drawCurve(canvas, longitudinal, forward.x, forward.total, kTotalDashed);
  drawCurve(canvas, longitudinal, back.x, back.total, kTotalStroke);
  drawAxes(canvas, longitudinal, "theta_i  incident inclination (degrees)", yTitle);
  canvas.text({longitudinal.area.x0, top - 32},
              "(a)  Longitudinal slice, each lobe at its peak azimuth", kLabelSize, kText);
  canvas.text({longitudinal.area.x0, top - 12},
              "R, TRT at phi = 0;  TT at 180;  G at phiG = " + number(phiG) +
                  ".   Total S at phi = 0 solid, 180 dashed",
              kNoteSize, kDimText);

  drawGrid(canvas, azimuthal);
  drawMarker(canvas, azimuthal, phiG, "glint");
  drawMarker(canvas, azimuthal, -phiG, "glint");
  for (int l : {kD, kTT, kTRT, kG, kR})
    if (lobeShown(bsdf, l)) drawCurve(canvas, azimuthal, cone.x, cone.lobe[l], lobeStroke(l));
  drawCurve(canvas, azimuthal, cone.x, cone.total, kTotalStroke);
  drawAxes(canvas, azimuthal, "phi = phi_o - phi_i  relative azimuth (degrees)", yTitle);
  canvas.text({azimuthal.area.x0, top - 32},
              "(b)  Azimuthal slice on the specular cone theta_i = -theta_o = " + number(-s.thetaO),
              kLabelSize, kText);
  canvas.text({azimuthal.area.x0, top - 12},
              "phi = 0 is back-scattering (R, TRT), +-180 forward (TT)", kNoteSize, kDimText);
  return canvas.image();
}

}  // namespace app
