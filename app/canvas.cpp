#include "app/canvas.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <OpenImageIO/imagebufalgo.h>

namespace app {
namespace {

// Pixel bounds [x0, x1) x [y0, y1) of a rectangle grown by `margin`, inside the image.
struct PixelBox {
  int x0, y0, x1, y1;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

PixelBox pixelBox(Rect r, float margin, PixelBox limit) {
  return {std::max(limit.x0, static_cast<int>(std::floor(r.x0 - margin))),
          std::max(limit.y0, static_cast<int>(std::floor(r.y0 - margin))),
          std::min(limit.x1, static_cast<int>(std::ceil(r.x1 + margin))),
          std::min(limit.y1, static_cast<int>(std::ceil(r.y1 + margin)))};
}

OIIO::ImageBufAlgo::TextAlignX oiioAlign(HAlign h) {
  using OIIO::ImageBufAlgo::TextAlignX;
  switch (h) {
    case HAlign::Left:
      return TextAlignX::Left;
    case HAlign::Center:
      return TextAlignX::Center;
    case HAlign::Right:
      return TextAlignX::Right;
  }
  return TextAlignX::Left;
}

OIIO::ImageBufAlgo::TextAlignY oiioAlign(VAlign v) {
  using OIIO::ImageBufAlgo::TextAlignY;
  switch (v) {
    case VAlign::Top:
      return TextAlignY::Top;
    case VAlign::Center:
      return TextAlignY::Center;
    case VAlign::Baseline:
      return TextAlignY::Baseline;
    case VAlign::Bottom:
      return TextAlignY::Bottom;
  }
  return TextAlignY::Baseline;
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background, std::string fontPath)
    : width_(width),
      height_(height),
      image_(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT)),
      fontPath_(std::move(fontPath)),
      hasFont_(std::filesystem::is_regular_file(fontPath_)) {
  const float values[3] = {background.r, background.g, background.b};
  OIIO::ImageBufAlgo::fill(image_, values);
}

void Canvas::blend(int x, int y, Rgb color, float alpha) {
  float* pixel = static_cast<float*>(image_.localpixels()) + 3 * (size_t(y) * width_ + x);
  pixel[0] += alpha * (color.r - pixel[0]);
  pixel[1] += alpha * (color.g - pixel[1]);
  pixel[2] += alpha * (color.b - pixel[2]);
}

void Canvas::fillRect(Rect r, Rgb color, float opacity) {
  const PixelBox box = pixelBox(r, 0, {0, 0, width_, height_});
  for (int y = box.y0; y < box.y1; ++y) {
    for (int x = box.x0; x < box.x1; ++x) {
      // Fractional coverage of edge pixels keeps thin boxes and ticks crisp but not jagged.
      const float cx = std::min(r.x1, x + 1.0f) - std::max(r.x0, float(x));
      const float cy = std::min(r.y1, y + 1.0f) - std::max(r.y0, float(y));
      if (cx > 0 && cy > 0) blend(x, y, color, opacity * cx * cy);
    }
  }
}

void Canvas::strokePolyline(std::span<const Point2> points, const Stroke& stroke, Rect clip) {
  if (points.size() < 2) return;
  const PixelBox area = pixelBox(clip, 0, {0, 0, width_, height_});
  if (area.empty()) return;
  const int maskWidth = area.x1 - area.x0;
  std::vector<float> coverage(size_t(maskWidth) * (area.y1 - area.y0), 0.0f);
  PixelBox touched{area.x1, area.y1, area.x0, area.y0};

  const float halfWidth = 0.5f * stroke.width;
  const float period = stroke.dash + stroke.gap;
  float arcStart = 0;  // length along the line where the current segment starts, for dashes
  for (size_t k = 0; k + 1 < points.size(); ++k) {
    const Point2 a = points[k], b = points[k + 1];
    const float dx = b.x - a.x, dy = b.y - a.y;
    const float length2 = dx * dx + dy * dy;
    const float length = std::sqrt(length2);
    const Rect bounds{std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x),
                      std::max(a.y, b.y)};
    const PixelBox box = pixelBox(bounds, halfWidth + 1, area);
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        // Distance from the pixel centre to the segment.
        const float px = x + 0.5f - a.x, py = y + 0.5f - a.y;
        const float t = length2 > 0 ? std::clamp((px * dx + py * dy) / length2, 0.0f, 1.0f) : 0;
        const float ex = px - t * dx, ey = py - t * dy;
        const float c = std::clamp(halfWidth + 0.5f - std::sqrt(ex * ex + ey * ey), 0.0f, 1.0f);
        if (c <= 0) continue;
        if (stroke.dash > 0 && std::fmod(arcStart + t * length, period) > stroke.dash) continue;
        float& m = coverage[size_t(y - area.y0) * maskWidth + (x - area.x0)];
        m = std::max(m, c);
        touched = {std::min(touched.x0, x), std::min(touched.y0, y), std::max(touched.x1, x + 1),
                   std::max(touched.y1, y + 1)};
      }
    }
    arcStart += length;
  }

  for (int y = touched.y0; y < touched.y1; ++y) {
    for (int x = touched.x0; x < touched.x1; ++x) {
      const float c = coverage[size_t(y - area.y0) * maskWidth + (x - area.x0)];
      if (c > 0) blend(x, y, stroke.color, c * stroke.opacity);
    }
  }
}

void Canvas::strokeLine(Point2 a, Point2 b, const Stroke& stroke, Rect clip) {
  const Point2 points[2] = {a, b};
  strokePolyline(points, stroke, clip);
}

void Canvas::text(Point2 at, std::string_view utf8, int size, Rgb color, HAlign h, VAlign v) {
  if (!hasFont_ || utf8.empty()) return;
  const float values[3] = {color.r, color.g, color.b};
  OIIO::ImageBufAlgo::render_text(image_, std::lround(at.x), std::lround(at.y), utf8, size,
                                  fontPath_, values, oiioAlign(h), oiioAlign(v));
}

void Canvas::verticalText(Point2 at, std::string_view utf8, int size, Rgb color) {
  if (!hasFont_ || utf8.empty()) return;
  const OIIO::ROI extent = OIIO::ImageBufAlgo::text_size(utf8, size, fontPath_);
  if (!extent.defined()) return;
  // Render the coverage upright into a scratch image, turn it, then blend it in the colour.
  constexpr int kPad = 2;
  OIIO::ImageBuf upright(OIIO::ImageSpec(extent.width() + 2 * kPad, extent.height() + 2 * kPad, 1,
                                         OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::zero(upright);
  const float white = 1;
  OIIO::ImageBufAlgo::render_text(upright, kPad - extent.xbegin, kPad - extent.ybegin, utf8, size,
                                  fontPath_, OIIO::cspan<float>(&white, 1));
  const OIIO::ImageBuf turned = OIIO::ImageBufAlgo::rotate270(upright);

  const OIIO::ImageSpec& spec = turned.spec();
  const int x0 = std::lround(at.x - 0.5f * spec.width);
  const int y0 = std::lround(at.y - 0.5f * spec.height);
  for (int y = 0; y < spec.height; ++y) {
    for (int x = 0; x < spec.width; ++x) {
      const int cx = x0 + x, cy = y0 + y;
      if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) continue;
      const float alpha = turned.getchannel(spec.x + x, spec.y + y, 0, 0);
      if (alpha > 0) blend(cx, cy, color, std::min(alpha, 1.0f));
    }
  }
}

float Canvas::textWidth(std::string_view utf8, int size) const {
  if (!hasFont_ || utf8.empty()) return 0;
  const OIIO::ROI extent = OIIO::ImageBufAlgo::text_size(utf8, size, fontPath_);
  return extent.defined() ? float(extent.width()) : 0;
}

}  // namespace app
