// The rendered pixels of the crop window: premultiplied linear RGBA and depth. Buckets write
// disjoint rectangles of it, so concurrent writers need no locking.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace reyes {

struct Pixel {
  float r = 0, g = 0, b = 0, a = 0;
  float z = std::numeric_limits<float>::infinity();  // camera-space depth; infinity: nothing
};

class Framebuffer {
 public:
  // The raster pixels [x0, x1) x [y0, y1); an empty range gives an empty image.
  Framebuffer(int x0, int x1, int y0, int y1);

  int x0() const { return x0_; }
  int y0() const { return y0_; }
  int x1() const { return x0_ + width_; }
  int y1() const { return y0_ + height_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool contains(int x, int y) const { return x >= x0_ && x < x1() && y >= y0_ && y < y1(); }

  // Pixels by raster coordinates; (x, y) must be inside.
  Pixel& at(int x, int y) { return pixels_[index(x, y)]; }
  const Pixel& at(int x, int y) const { return pixels_[index(x, y)]; }

  // Row-major, starting at (x0, y0).
  const std::vector<Pixel>& pixels() const { return pixels_; }

 private:
  size_t index(int x, int y) const {
    return static_cast<size_t>(y - y0_) * static_cast<size_t>(width_) +
           static_cast<size_t>(x - x0_);
  }

  int x0_, y0_, width_, height_;
  std::vector<Pixel> pixels_;
};

}  // namespace reyes
