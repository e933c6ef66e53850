#include "reyes/framebuffer.h"

#include <algorithm>

namespace reyes {

Framebuffer::Framebuffer(int x0, int x1, int y0, int y1)
    : x0_(x0),
      y0_(y0),
      width_(std::max(0, x1 - x0)),
      height_(std::max(0, y1 - y0)),
      pixels_(static_cast<size_t>(width_) * static_cast<size_t>(height_)) {}

}  // namespace reyes
