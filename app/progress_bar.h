// A one-line progress bar with an ETA on stderr, redrawn in place.
#pragma once

#include <chrono>
#include <string>

namespace app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)) {}
  // Draws `done` of `total`; redraws at most a few times a second, and always at the end.
  void update(int done, int total);
  // Ends the line.
  void finish();

 private:
  std::string label_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point lastDraw_{};
  bool drawn_ = false;
};

}  // namespace app
