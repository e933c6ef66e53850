#include "app/progress_bar.h"

#include <cstdio>

namespace app {

void ProgressBar::update(int done, int total) {
  using namespace std::chrono;
  const auto now = steady_clock::now();
  if (done < total && drawn_ && now - lastDraw_ < milliseconds(200)) return;
  lastDraw_ = now;
  drawn_ = true;
  const double fraction = total > 0 ? static_cast<double>(done) / total : 1.0;
  const double elapsed = duration<double>(now - start_).count();
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  char eta[32] = "--";
  if (done > 0 && done < total)
    std::snprintf(eta, sizeof eta, "%.0fs", elapsed * (1 - fraction) / fraction);
  else if (done >= total)
    std::snprintf(eta, sizeof eta, "done in %.1fs", elapsed);
  std::fprintf(stderr, "\r%s [%s] %3.0f%%  %d/%d  ETA %s   ", label_.c_str(), bar.c_str(),
               100 * fraction, done, total, eta);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

}  // namespace app
