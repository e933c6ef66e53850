// The reconstruction filters of RiPixelFilter. A filter is a weight w(x, y) of the offset from a
// pixel's centre to a sample, non-zero only inside its xwidth x ywidth box (in pixels); a pixel's
// value is the weighted mean of the samples in that box (RISpec 3.2, section 4.1.4).
//
//  box          1 inside the box.
//  triangle     (1 - |x|/(xwidth/2)) (1 - |y|/(ywidth/2)), RISpec's filter with its well-known
//               typo corrected (the published code divides 1 - |x| by the half width).
//  gaussian     exp(-2 (x'^2 + y'^2)) with x' = 2x/xwidth, y' = 2y/ywidth (RiGaussianFilter), so
//               the box edge is at 2 standard deviations whatever the width.
//  catmull-rom  RiCatmullRomFilter: radial, with r = |(4x/xwidth, 4y/ywidth)|, so that the
//               support is the ellipse inscribed in the box; at RenderMan's usual width 4 this is
//               exactly RISpec's filter (r in pixels).
//  mitchell     Mitchell-Netravali with B = C = 1/3, separable, each axis scaled so that the
//               cubic's support [-2, 2] spans the width (PRMan's and pbrt's mitchell).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace reyes {

class PixelFilter {
 public:
  enum class Kind { Box, Triangle, Gaussian, CatmullRom, Mitchell };

  // Filters wider than this many pixels are rejected as absurd: they would make every bucket
  // compute a margin of samples larger than itself.
  static constexpr float kMaxWidth = 32;

  // RenderMan's default: gaussian 2 x 2.
  PixelFilter() = default;

  // The filter RiPixelFilter names, or nothing (and the reason in *error) for an unknown name or a
  // width that is not a finite number in (0, kMaxWidth].
  static std::optional<PixelFilter> create(std::string_view name, float xwidth, float ywidth,
                                           std::string* error = nullptr);
  static std::optional<Kind> kindNamed(std::string_view name);

  Kind kind() const { return kind_; }
  std::string_view name() const;
  float xWidth() const { return xWidth_; }
  float yWidth() const { return yWidth_; }
  float radiusX() const { return 0.5f * xWidth_; }
  float radiusY() const { return 0.5f * yWidth_; }

  // How many pixels beyond a pixel can hold samples inside its filter box: the largest integer
  // k with k < radius + 1/2 (a sample of pixel p + k lies in [p + k, p + k + 1)).
  int marginX() const { return margin(radiusX()); }
  int marginY() const { return margin(radiusY()); }

  // Whether a sample at offset (dx, dy) from a pixel centre is inside the filter box. The box is
  // half-open, [-r, r), so that with a box filter of width 1 every sample belongs to exactly one
  // pixel.
  bool inSupport(float dx, float dy) const {
    return dx >= -radiusX() && dx < radiusX() && dy >= -radiusY() && dy < radiusY();
  }

  // The weight of a sample at offset (x, y) from the pixel centre; symmetric in x and y, and zero
  // outside the box. Not normalised: the hider divides by the sum of the weights it uses.
  float evaluate(float x, float y) const;

 private:
  PixelFilter(Kind kind, float xwidth, float ywidth)
      : kind_(kind), xWidth_(xwidth), yWidth_(ywidth) {}
  static int margin(float radius);

  Kind kind_ = Kind::Gaussian;
  float xWidth_ = 2, yWidth_ = 2;
};

}  // namespace reyes
