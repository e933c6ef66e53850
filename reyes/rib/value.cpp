#include "reyes/rib/value.h"

#include <climits>
#include <cmath>

namespace reyes::rib {

bool isInt(double x) {
  return x == std::floor(x) && x >= double(INT_MIN) && x <= double(INT_MAX);
}

std::vector<float> Value::floats() const {
  return std::vector<float>(numbers.begin(), numbers.end());
}

std::vector<int> Value::ints() const {
  return std::vector<int>(numbers.begin(), numbers.end());
}

bool startsValue(const Token& token) {
  return token.kind == TokenKind::Number || token.kind == TokenKind::String ||
         token.kind == TokenKind::ArrayBegin;
}

std::optional<Value> readValue(Tokenizer& tokenizer, Diagnostics& diag) {
  Value value;
  value.location = tokenizer.current().location;
  value.bracketed = tokenizer.current().kind == TokenKind::ArrayBegin;
  if (value.bracketed) tokenizer.advance();
  for (;;) {
    const Token& token = tokenizer.current();
    if (token.kind == TokenKind::Number) {
      if (!value.strings.empty()) break;
      if (!value.firstNonInteger && !isInt(token.number))
        value.firstNonInteger = {token.location, std::string(token.lexeme)};
      value.numbers.push_back(token.number);
    } else if (token.kind == TokenKind::String) {
      if (!value.numbers.empty()) break;
      value.strings.push_back(token.string);
    } else if (token.kind == TokenKind::ArrayEnd && value.bracketed) {
      tokenizer.advance();
      return value;
    } else if (token.kind == TokenKind::ArrayBegin) {
      diag.error(token.location, "arrays do not nest");
      return std::nullopt;
    } else if (token.kind == TokenKind::Invalid) {
      return std::nullopt;
    } else {
      diag.error(value.location, "unterminated array: missing ']' before " + describe(token));
      return std::nullopt;
    }
    tokenizer.advance();
    if (!value.bracketed) return value;
  }
  diag.error(tokenizer.current().location, "an array holds numbers or strings, never both");
  return std::nullopt;
}

}  // namespace reyes::rib
