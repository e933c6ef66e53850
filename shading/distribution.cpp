#include "shading/distribution.h"

#include <algorithm>
#include <cmath>

namespace shading {
namespace {

// The largest float below 1: where u in [0, 1) ends.
constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

float clampUnit(float u) {
  return u >= 0 ? std::min(u, kOneMinusEpsilon) : 0.0f;
}  // NaN -> 0

}  // namespace

Distribution1D::Distribution1D(std::span<const float> f) : func_(f.size()), cdf_(f.size() + 1) {
  // Sums in double: a float sum of a large map drops small cells and can overflow.
  double sum = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    func_[i] = std::isfinite(f[i]) && f[i] > 0 ? f[i] : 0.0f;
    sum += func_[i];
  }
  const size_t n = f.size();
  if (n == 0) return;
  uniform_ = !(sum > 0);
  integral_ = sum / static_cast<double>(n);
  double running = 0;
  for (size_t i = 0; i < n; ++i) {
    running += uniform_ ? 1.0 : func_[i];
    cdf_[i + 1] = static_cast<float>(running / (uniform_ ? static_cast<double>(n) : sum));
  }
  cdf_[n] = 1;  // exactly, so that every u below 1 finds a cell
}

size_t Distribution1D::cellOf(float x) const {
  const size_t n = func_.size();
  if (n == 0 || !(x > 0)) return 0;
  return std::min(static_cast<size_t>(static_cast<double>(x) * static_cast<double>(n)), n - 1);
}

size_t Distribution1D::findCell(float u) const {
  // The cell with cdf[i] <= u < cdf[i + 1]: never one of zero width, since u < 1 = cdf[n].
  const auto above = std::upper_bound(cdf_.begin(), cdf_.end(), u);
  return static_cast<size_t>(std::max<std::ptrdiff_t>(above - cdf_.begin(), 1)) - 1;
}

float Distribution1D::cellDensity(size_t cell) const {
  if (uniform_) return 1;
  return static_cast<float>(func_[cell] / integral_);
}

float Distribution1D::sampleContinuous(float u, float* pdf, size_t* cell) const {
  const size_t n = func_.size();
  if (n == 0) {
    if (pdf) *pdf = 0;
    if (cell) *cell = 0;
    return 0;
  }
  u = clampUnit(u);
  const size_t i = findCell(u);
  const float width = cdf_[i + 1] - cdf_[i];
  const float within = std::clamp((u - cdf_[i]) / width, 0.0f, 1.0f);
  float x = std::min(static_cast<float>((static_cast<double>(i) + within) / static_cast<double>(n)),
                     kOneMinusEpsilon);
  // Rounding may carry x across a cell boundary; a step of one ulp brings it back.
  while (cellOf(x) > i)
    x = std::nextafter(x, 0.0f);
  while (cellOf(x) < i)
    x = std::nextafter(x, 1.0f);
  if (pdf) *pdf = cellDensity(i);
  if (cell) *cell = i;
  return x;
}

size_t Distribution1D::sampleDiscrete(float u, float* probability, float* remapped) const {
  if (func_.empty()) {
    if (probability) *probability = 0;
    if (remapped) *remapped = 0;
    return 0;
  }
  u = clampUnit(u);
  const size_t i = findCell(u);
  if (probability) *probability = discreteProbability(i);
  if (remapped) *remapped = std::min((u - cdf_[i]) / (cdf_[i + 1] - cdf_[i]), kOneMinusEpsilon);
  return i;
}

float Distribution1D::discreteProbability(size_t cell) const {
  if (cell >= func_.size()) return 0;
  return cellDensity(cell) / static_cast<float>(func_.size());
}

float Distribution1D::density(float x) const {
  if (func_.empty() || !(x >= 0 && x <= 1)) return 0;
  return cellDensity(cellOf(x));
}

Distribution2D::Distribution2D(std::span<const float> f, int width, int height) {
  if (width <= 0 || height <= 0 ||
      static_cast<size_t>(width) * static_cast<size_t>(height) != f.size())
    return;
  rows_.reserve(static_cast<size_t>(height));
  std::vector<float> rowIntegrals(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) {
    rows_.emplace_back(
        f.subspan(static_cast<size_t>(y) * static_cast<size_t>(width), static_cast<size_t>(width)));
    rowIntegrals[static_cast<size_t>(y)] = rows_.back().integral();
  }
  marginal_ = Distribution1D(rowIntegrals);
}

Vec2 Distribution2D::sample(Vec2 u, float* pdf) const {
  if (rows_.empty()) {
    *pdf = 0;
    return {};
  }
  float rowPdf, columnPdf;
  size_t row;
  const float y = marginal_.sampleContinuous(u.y, &rowPdf, &row);
  const float x = rows_[row].sampleContinuous(u.x, &columnPdf);
  *pdf = rowPdf * columnPdf;
  return {x, y};
}

float Distribution2D::density(Vec2 p) const {
  if (rows_.empty()) return 0;
  const float rowDensity = marginal_.density(p.y);
  if (rowDensity == 0) return 0;
  return rowDensity * rows_[marginal_.cellOf(p.y)].density(p.x);
}

}  // namespace shading
