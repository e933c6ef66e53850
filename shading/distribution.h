// Piecewise-constant distributions for sampling tabulated functions (pbrt's Distribution1D and
// 2D): environment maps by luminance, lights by power, area-light triangles by area.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "shading/vecmath.h"

namespace shading {

// f over [0, 1) in equal cells. Negative or non-finite values count as 0; an all-zero function
// samples uniformly. An empty one (no cells) samples nothing: every density and probability is 0.
// Any u is accepted: values outside [0, 1) (and NaN) are clamped into it.
class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(std::span<const float> f);

  size_t size() const { return func_.size(); }
  float integral() const { return static_cast<float>(integral_); }  // of f over [0, 1)
  // A continuous sample in [0, 1), its density, and the cell it fell in: always
  // cellOf(result) == *cell, so that a caller that looks the cell up again from the sample
  // finds the same one.
  float sampleContinuous(float u, float* pdf, size_t* cell = nullptr) const;
  // A cell with probability f[i] / sum f, and that probability. `remapped` receives u's
  // position within the cell's share of [0, 1), uniform in [0, 1) again, so that one random
  // number picks a cell and then a point within it.
  size_t sampleDiscrete(float u, float* probability = nullptr, float* remapped = nullptr) const;
  float discreteProbability(size_t cell) const;
  float density(float x) const;  // of sampleContinuous at x in [0, 1]; 0 outside
  size_t cellOf(float x) const;  // the cell x in [0, 1] lies in (the last one for x = 1)

 private:
  size_t findCell(float u) const;
  float cellDensity(size_t cell) const;

  std::vector<float> func_;
  std::vector<float> cdf_;  // size() + 1 entries from 0 to exactly 1
  double integral_ = 0;
  bool uniform_ = false;  // every value was 0: sampled uniformly
};

// f over [0, 1)^2 on a width x height grid, row after row (x across a row, y down the rows);
// sampled by a marginal over rows and a conditional within the row. A grid whose size does
// not match f is empty and samples nothing.
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(std::span<const float> f, int width, int height);

  // A point in [0, 1)^2 in the cell it was drawn from, and its density with respect to area.
  Vec2 sample(Vec2 u, float* pdf) const;
  float density(Vec2 p) const;

 private:
  std::vector<Distribution1D> rows_;
  Distribution1D marginal_;
};

}  // namespace shading
