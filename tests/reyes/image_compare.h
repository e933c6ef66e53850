// Stored-image regression with idiff (openimageio-tools, on PATH), for the few small float EXR
// references the tests keep. The default thresholds are testing.md's, the range OSL's test
// suite uses: a pixel fails when it differs by more than 0.004 (absolute) and 0.001
// (relative), 0.02 % of the pixels may fail, and no pixel may differ by more than 0.01.
//
//   const ImageComparison c = compareImages(rendered, reference);
//   INFO(c.output);
//   CHECK(c.passed);
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>

namespace reyes::test {

struct IdiffThresholds {
  double fail = 0.004;          // -fail
  double failRelative = 0.001;  // -failrelative
  double failPercent = 0.02;    // -failpercent (percent of the pixels)
  double hardFail = 0.01;       // -hardfail
};

struct ImageComparison {
  bool passed = false;
  // idiff's exit status: 0 identical within the thresholds, 1 a warning (a pass), 2 failure,
  // 3 different sizes, 4 a file could not be read; -1 when idiff did not run to completion.
  int status = -1;
  std::string output;  // everything idiff printed
};

namespace detail {

// A single-quoted shell word: the paths come from tests, but may hold spaces.
inline std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

inline std::string number(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

}  // namespace detail

// Compares `result` against `reference`; writes the absolute difference to `differenceImage`
// when one is named (handy to keep beside a failing test's output).
inline ImageComparison compareImages(const std::string& result, const std::string& reference,
                                     const IdiffThresholds& t = {},
                                     const std::string& differenceImage = {}) {
  using detail::number;
  using detail::shellQuoted;
  std::string command = "idiff -fail " + number(t.fail) + " -failrelative " +
                        number(t.failRelative) + " -failpercent " + number(t.failPercent) +
                        " -hardfail " + number(t.hardFail);
  if (!differenceImage.empty()) command += " -abs -o " + shellQuoted(differenceImage);
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) about " " + std::string&&.
  command.append(" ").append(shellQuoted(result)).append(" ").append(shellQuoted(reference));
  command += " 2>&1";

  ImageComparison c;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    c.output = "could not run: " + command;
    return c;
  }
  char buffer[512];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0)
    c.output.append(buffer, n);
  const int raw = pclose(pipe);
  c.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  c.passed = c.status == 0 || c.status == 1;
  return c;
}

}  // namespace reyes::test
