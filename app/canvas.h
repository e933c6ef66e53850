// A small raster canvas for charts: anti-aliased strokes, filled boxes and text (FreeType, through
// OpenImageIO) over an RGB image with display-referred values in [0, 1].
#pragma once

#include <span>
#include <string>
#include <string_view>

#include <OpenImageIO/imagebuf.h>

namespace app {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

struct Point2 {
  float x = 0, y = 0;  // pixels, y down; pixel (i, j) covers [i, i+1) x [j, j+1)
};

struct Rect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
};

struct Stroke {
  Rgb color;
  float width = 1;  // pixels
  float opacity = 1;
  float dash = 0, gap = 0;  // dash and gap lengths in pixels; dash = 0 draws a solid line
};

enum class HAlign { Left, Center, Right };
enum class VAlign { Top, Center, Baseline, Bottom };

class Canvas {
 public:
  // Text is drawn with the TrueType font at `fontPath`; without it, text calls draw nothing.
  Canvas(int width, int height, Rgb background, std::string fontPath);

  int width() const { return width_; }
  int height() const { return height_; }
  bool hasFont() const { return hasFont_; }
  const OIIO::ImageBuf& image() const { return image_; }

  void fillRect(Rect r, Rgb color, float opacity = 1);
  // A polyline with round joins, clipped to `clip`. Each pixel is covered once per call, so
  // overlapping segments of one line do not darken where they meet.
  void strokePolyline(std::span<const Point2> points, const Stroke& stroke, Rect clip);
  void strokeLine(Point2 a, Point2 b, const Stroke& stroke, Rect clip);

  void text(Point2 at, std::string_view utf8, int size, Rgb color, HAlign h = HAlign::Left,
            VAlign v = VAlign::Baseline);
  // The same text turned 90 degrees counter-clockwise (reading upward), centred on `at`.
  void verticalText(Point2 at, std::string_view utf8, int size, Rgb color);
  float textWidth(std::string_view utf8, int size) const;

 private:
  void blend(int x, int y, Rgb color, float alpha);

  int width_, height_;
  OIIO::ImageBuf image_;
  std::string fontPath_;
  bool hasFont_;
};

}  // namespace app
