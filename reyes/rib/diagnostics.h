// Collects the errors and warnings found in RIB input, formatted like a compiler's:
//   FILE:LINE:COL: error: message
//     included from FILE:LINE:COL
#pragma once

#include <cstddef>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "reyes/rib/source_location.h"

namespace reyes::rib {

enum class Severity { Warning, Error };

struct Diagnostic {
  Severity severity;
  SourceLocation location;
  std::string message;

  // The message line followed by one "  included from FILE:LINE:COL" line per enclosing
  // archive, innermost first; lines are separated (not terminated) by '\n'.
  std::string str() const;
};

// Thread-safe, so that renderer threads can report into the same collection as the parser.
class Diagnostics {
 public:
  // Every message is also written to `echo` (with a trailing newline) as it is reported.
  explicit Diagnostics(std::ostream* echo = nullptr) : echo_(echo) {}

  void error(const SourceLocation& location, std::string message);
  void warning(const SourceLocation& location, std::string message);

  int errorCount() const;
  int warningCount() const;

  // Garbage input can produce an error per token. Beyond `limit` messages of a severity only
  // the count grows, and the parser stops once the error limit is reached.
  void setLimit(int limit);
  bool errorLimitReached() const;

  // The stored messages, in the order they were reported.
  std::vector<Diagnostic> messages() const;
  // All stored messages, each followed by '\n'.
  std::string str() const;

 private:
  void report(Severity severity, const SourceLocation& location, std::string message);

  mutable std::mutex mutex_;
  std::ostream* echo_;
  std::vector<Diagnostic> messages_;
  int errors_ = 0;
  int warnings_ = 0;
  int limit_ = 1000;
};

// `text` in double quotes for a message, with control characters escaped and anything past
// 40 bytes elided: input text may be a megabyte of garbage.
std::string quote(std::string_view text);

}  // namespace reyes::rib
