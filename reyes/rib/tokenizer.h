// The RIB lexer (RISpec 3.2 ASCII encoding; rib.md, "Lexing").
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "reyes/rib/diagnostics.h"
#include "reyes/rib/source_location.h"

namespace reyes::rib {

enum class TokenKind {
  Word,        // a bare word: a request name
  Number,      // integers and reals alike
  String,      // "..."
  ArrayBegin,  // [
  ArrayEnd,    // ]
  Invalid,     // a lexical error, already reported
  EndOfInput,
};

struct Token {
  TokenKind kind = TokenKind::EndOfInput;
  std::string_view lexeme;  // the bytes as written, quotes and escapes included
  double number = 0;        // Number: finite and within float range
  std::string string;       // String: the contents with escapes decoded
  SourceLocation location;
};

// How a token reads in a message: 5, "abc", WorldBegin, '[', end of input.
std::string describe(const Token& token);

// A one-token cursor over RIB text. The current token is reused in place, so that arrays of
// millions of numbers cost no allocation per token.
class Tokenizer {
 public:
  // `text` must outlive the tokenizer. Lexical errors are reported to `diag`; each produces
  // one Invalid token. Binary RIB (a byte >= 0200 outside strings and comments) is reported
  // once and ends the input.
  Tokenizer(std::string_view text, std::shared_ptr<const SourceFile> file, Diagnostics& diag);

  const Token& current() const { return token_; }
  void advance();
  // Error recovery: advances to the next request (bare word) or the end of input, unless the
  // current token is already one of them.
  void skipToNextRequest();

 private:
  void skipWhitespaceAndComments();
  void lexNumber();
  void lexString();
  void lexWord();
  void lexUnexpected();
  void lexEscape();
  // The digits of an octal escape \ddd; `at` is the backslash.
  void lexOctalEscape(const SourceLocation& at);

  bool atEnd() const { return pos_ >= text_.size(); }
  char peek(std::size_t ahead = 0) const;
  // Consumes one byte, or a whole CR LF pair, keeping line and column up to date. Lines and
  // columns saturate at INT_MAX.
  void consume();
  void moveColumn(std::size_t bytes);
  std::size_t skipRun();  // to the next delimiter; returns the new position
  SourceLocation here() const;
  // Reports an error and makes the current token Invalid.
  void fail(const SourceLocation& location, const std::string& message);

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  std::size_t tokenStart_ = 0;
  bool tokenFailed_ = false;
  Token token_;
  Diagnostics& diag_;
};

}  // namespace reyes::rib
