// Command-line parsing shared by the programs in app/: options declared as a table, parsed into
// strings, and converted to numbers with messages that name the option. Bad use is reported by
// throwing UsageError; main() prints it and exits with status 2 (interface.md, section 1).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace app {

// Exit status for bad command-line use.
inline constexpr int kUsageExitStatus = 2;

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string_view name;        // "--theta-o"
  std::string_view alias;       // "-o", or empty
  int valueCount = 1;           // 0 for a flag; the values follow the option as separate words
  std::string_view valueNames;  // shown in the help text, e.g. "T" or "X0 X1 Y0 Y1"
  std::string_view help;
};

// The options found on a command line, by their spec's long name, and the remaining words.
class ParsedOptions {
 public:
  bool has(std::string_view name) const { return values_.contains(std::string(name)); }
  // The values of the last occurrence of `name`; empty if it was not given.
  std::span<const std::string> values(std::string_view name) const;
  const std::vector<std::string>& positional() const { return positional_; }

  // Typed access. Each throws UsageError naming the option if the value is malformed, and the
  // `required` forms if the option is missing.
  std::string text(std::string_view name, std::string_view fallback) const;
  std::string requiredText(std::string_view name) const;
  double number(std::string_view name, double fallback) const;
  double requiredNumber(std::string_view name) const;
  int64_t integer(std::string_view name, int64_t fallback, int64_t min, int64_t max) const;
  int64_t requiredInteger(std::string_view name, int64_t min, int64_t max) const;
  // One of `choices`, e.g. "importance" or "uniform".
  std::string choice(std::string_view name, std::initializer_list<std::string_view> choices,
                     std::string_view fallback) const;

 private:
  friend ParsedOptions parseOptions(std::span<const std::string> args,
                                    std::span<const OptionSpec> specs);
  const std::string& single(std::string_view name) const;

  std::map<std::string, std::vector<std::string>, std::less<>> values_;
  std::vector<std::string> positional_;
};

// Parses `args` (the words after the program and command names). Accepts "--name value ...",
// "--name=value" for single-valued options, and "--" to end the options; a word that starts
// with '-' but is not a negative number is an option. Throws UsageError for an unknown option
// or a missing value. Values are taken verbatim, so "--phi-o -90" works.
ParsedOptions parseOptions(std::span<const std::string> args, std::span<const OptionSpec> specs);

// "  --theta-o T        view inclination..." lines for a help text, aligned in two columns.
std::string formatOptionHelp(std::span<const OptionSpec> specs);

// Strict conversions: the whole of `text` must be the number. On failure they return nothing and
// set `error` to why ("expected a number, got 'abc'"), for the caller to prefix with a position.
std::optional<double> parseFiniteNumber(std::string_view text, std::string& error);
std::optional<int64_t> parseInteger(std::string_view text, int64_t min, int64_t max,
                                    std::string& error);

}  // namespace app
