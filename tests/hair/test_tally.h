// Collects the failures of a loop over thousands of comparisons, so that a test reports how many
// failed and the first few exact inputs instead of thousands of assertion lines.
#pragma once

#include <catch2/catch.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace hairtest {

class Tally {
 public:
  // Records one comparison; `describe` builds the message only when it failed.
  template <class Describe>
  void check(bool ok, Describe&& describe) {
    ++checks_;
    if (ok) return;
    ++failures_;
    if (messages_.size() < kMaxMessages) messages_.push_back(describe());
  }
  long checks() const { return checks_; }
  long failures() const { return failures_; }
  std::string report() const {
    std::ostringstream s;
    s << failures_ << " of " << checks_ << " comparisons failed";
    for (const std::string& m : messages_)
      s << "\n  " << m;
    return s.str();
  }

 private:
  static constexpr size_t kMaxMessages = 12;
  long checks_ = 0, failures_ = 0;
  std::vector<std::string> messages_;
};

// Catch2 assertion for a tally: passes when nothing failed, and prints the first failures.
#define CHECK_TALLY(tally)          \
  do {                              \
    INFO((tally).report());         \
    CHECK((tally).failures() == 0); \
    CHECK((tally).checks() > 0);    \
  } while (false)

template <class... T>
std::string str(const T&... parts) {
  std::ostringstream s;
  s.precision(9);
  (s << ... << parts);
  return s.str();
}

}  // namespace hairtest
