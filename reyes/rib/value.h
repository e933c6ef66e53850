// Values as written in RIB: a bare number or string, or a bracketed array of either.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reyes/rib/diagnostics.h"
#include "reyes/rib/source_location.h"
#include "reyes/rib/tokenizer.h"

namespace reyes::rib {

struct Value {
  SourceLocation location;  // of the bare value, or of the '['
  bool bracketed = false;
  // One of the two is empty; both are for "[]", which is an empty array of either kind.
  std::vector<double> numbers;
  std::vector<std::string> strings;

  // The first number that is not an int (fractional or beyond int range), kept so that an
  // integer argument or parameter can point at it.
  struct NonInteger {
    SourceLocation location;
    std::string lexeme;
  };
  std::optional<NonInteger> firstNonInteger;

  bool holdsNumbers() const { return strings.empty(); }
  bool holdsStrings() const { return numbers.empty(); }
  std::vector<float> floats() const;
  // Requires !firstNonInteger.
  std::vector<int> ints() const;
};

// True if `x` is integral and within int range.
bool isInt(double x);

// True for the tokens a value starts with: a number, a string or '['.
bool startsValue(const Token& token);

// Reads the value at the tokenizer's current token, which must start one, and advances past
// it. Arrays don't nest and never mix numbers and strings. Returns nullopt on an error, which
// has been reported; the tokenizer then stands at the offending token.
std::optional<Value> readValue(Tokenizer& tokenizer, Diagnostics& diag);

}  // namespace reyes::rib
