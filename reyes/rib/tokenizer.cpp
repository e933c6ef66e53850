#include "reyes/rib/tokenizer.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <system_error>

namespace reyes::rib {

namespace {

// Character classes, looked up per byte: the lexer's inner loops run over megabytes of numbers.
enum CharClass : std::uint8_t {
  LineBreak = 1,   // CR, LF
  Whitespace = 2,  // space, tab, CR, LF
  Delimiter = 4,   // whitespace, '"', '[', ']', '#': ends a number or a run of bad characters
  Digit = 8,
  Letter = 16,
};

constexpr std::array<std::uint8_t, 256> charClasses = [] {
  std::array<std::uint8_t, 256> classes{};
  for (unsigned char c : {'\r', '\n'})
    classes[c] |= LineBreak;
  for (unsigned char c : {' ', '\t', '\r', '\n'})
    classes[c] |= Whitespace | Delimiter;
  for (unsigned char c : {'"', '[', ']', '#'})
    classes[c] |= Delimiter;
  for (int c = '0'; c <= '9'; ++c)
    classes[c] |= Digit;
  for (int c = 'a'; c <= 'z'; ++c)
    classes[c] |= Letter;
  for (int c = 'A'; c <= 'Z'; ++c)
    classes[c] |= Letter;
  return classes;
}();

bool is(char c, std::uint8_t charClass) {
  return charClasses[static_cast<unsigned char>(c)] & charClass;
}

bool isDigit(char c) {
  return is(c, Digit);
}
bool isLetter(char c) {
  return is(c, Letter);
}
bool isWordChar(char c) {
  return is(c, Letter | Digit) || c == '_';
}
bool isLineBreak(char c) {
  return is(c, LineBreak);
}
bool isWhitespace(char c) {
  return is(c, Whitespace);
}
bool isDelimiter(char c) {
  return is(c, Delimiter);
}

// The digits at text[i...], advancing i past them.
std::string_view digitsAt(std::string_view text, std::size_t& i) {
  std::size_t start = i;
  while (i < text.size() && isDigit(text[i]))
    ++i;
  return text.substr(start, i - start);
}

// The parts of a number, as matched by parseNumberSyntax.
struct NumberSyntax {
  std::string_view integerDigits, fractionDigits;
  int exponentSign = 1;
  std::string_view exponentDigits;
};

// Matches `text` against  [+-] digits [. digits] [(e|E) [+-] digits]  with at least one digit
// before the exponent. On failure `reason` says why when the cause is a lone sign or point or
// an empty exponent.
bool parseNumberSyntax(std::string_view text, NumberSyntax& syntax, std::string& reason) {
  std::size_t i = 0;
  if (text[i] == '+' || text[i] == '-') ++i;
  syntax.integerDigits = digitsAt(text, i);
  if (i < text.size() && text[i] == '.') syntax.fractionDigits = digitsAt(text, ++i);
  if (syntax.integerDigits.empty() && syntax.fractionDigits.empty()) {
    if (i == text.size()) reason = ": no digits";
    return false;
  }
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-'))
      syntax.exponentSign = text[i++] == '-' ? -1 : 1;
    syntax.exponentDigits = digitsAt(text, i);
    if (syntax.exponentDigits.empty()) {
      if (i == text.size()) reason = ": no digits in the exponent";
      return false;
    }
  }
  return i == text.size();
}

// from_chars reports overflow and underflow alike. Underflow is harmless (the value is zero),
// so tell the two apart by the decimal exponent of the leading significant digit.
bool underflows(const NumberSyntax& syntax) {
  long leading;
  std::size_t firstNonZero = syntax.integerDigits.find_first_not_of('0');
  if (firstNonZero != std::string_view::npos) {
    leading = static_cast<long>(syntax.integerDigits.size() - firstNonZero) - 1;
  } else {
    leading = -static_cast<long>(syntax.fractionDigits.find_first_not_of('0')) - 1;
  }
  constexpr long saturation = 1'000'000;  // far beyond any double exponent
  long exponent = 0;
  for (char c : syntax.exponentDigits)
    exponent = std::min(exponent * 10 + (c - '0'), saturation);
  return leading + syntax.exponentSign * exponent < 0;
}

}  // namespace

std::string describe(const Token& token) {
  switch (token.kind) {
    case TokenKind::String:
      return quote(token.string);
    case TokenKind::ArrayBegin:
      return "'['";
    case TokenKind::ArrayEnd:
      return "']'";
    case TokenKind::EndOfInput:
      return "end of input";
    default: {
      std::string shown = quote(token.lexeme);
      return shown.substr(1, shown.size() - 2);
    }
  }
}

Tokenizer::Tokenizer(std::string_view text, std::shared_ptr<const SourceFile> file,
                     Diagnostics& diag)
    : text_(text), diag_(diag) {
  token_.location.file = std::move(file);
  // A UTF-8 byte order mark is an editor's artefact, not binary RIB.
  if (text_.starts_with("\xEF\xBB\xBF")) pos_ = 3;
  advance();
}

char Tokenizer::peek(std::size_t ahead) const {
  return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
}

void Tokenizer::consume() {
  char c = text_[pos_++];
  if (c == '\r' && peek() == '\n') ++pos_;
  if (isLineBreak(c)) {
    line_ += line_ < INT_MAX;
    column_ = 1;
  } else {
    moveColumn(1);
  }
}

std::size_t Tokenizer::skipRun() {
  // A run holds no line break (line breaks are delimiters), so only the column moves.
  std::size_t start = pos_;
  while (!atEnd() && !isDelimiter(text_[pos_]))
    ++pos_;
  moveColumn(pos_ - start);
  return pos_;
}

void Tokenizer::moveColumn(std::size_t bytes) {
  // Saturates: generated RIB can hold gigabytes of numbers on one line.
  column_ = static_cast<int>(std::min<std::size_t>(column_ + bytes, INT_MAX));
}

SourceLocation Tokenizer::here() const {
  return {token_.location.file, line_, column_};
}

void Tokenizer::fail(const SourceLocation& location, const std::string& message) {
  diag_.error(location, message);
  tokenFailed_ = true;
}

void Tokenizer::skipWhitespaceAndComments() {
  while (!atEnd()) {
    char c = text_[pos_];
    if (isWhitespace(c)) {
      consume();
    } else if (c == '#') {  // also "##" structural comments: they carry nothing we use
      while (!atEnd() && !isLineBreak(text_[pos_]))
        consume();
    } else {
      return;
    }
  }
}

void Tokenizer::advance() {
  skipWhitespaceAndComments();
  token_.location.line = line_;
  token_.location.column = column_;
  tokenStart_ = pos_;
  tokenFailed_ = false;
  if (atEnd()) {
    token_.kind = TokenKind::EndOfInput;
    token_.lexeme = {};
    return;
  }
  char c = text_[pos_];
  if (static_cast<unsigned char>(c) >= 0200) {
    // One message, then stop: every later byte of a binary file would be an error too.
    fail(token_.location, "binary RIB is not supported");
    token_.kind = TokenKind::Invalid;
    token_.lexeme = text_.substr(pos_, 1);
    pos_ = text_.size();
    return;
  }
  if (c == '[' || c == ']') {
    consume();
    token_.kind = c == '[' ? TokenKind::ArrayBegin : TokenKind::ArrayEnd;
  } else if (c == '"') {
    lexString();
  } else if (isDigit(c) || c == '.' || c == '+' || c == '-') {
    lexNumber();
  } else if (isLetter(c) || c == '_') {
    lexWord();
  } else {
    lexUnexpected();
  }
  token_.lexeme = text_.substr(tokenStart_, pos_ - tokenStart_);
  if (tokenFailed_) token_.kind = TokenKind::Invalid;
}

void Tokenizer::skipToNextRequest() {
  while (token_.kind != TokenKind::Word && token_.kind != TokenKind::EndOfInput)
    advance();
}

void Tokenizer::lexWord() {
  std::size_t start = pos_;
  while (!atEnd() && isWordChar(text_[pos_]))
    ++pos_;
  moveColumn(pos_ - start);
  token_.kind = TokenKind::Word;
}

void Tokenizer::lexUnexpected() {
  std::string shown = quote(text_.substr(pos_, 1));
  fail(token_.location, "unexpected character '" + shown.substr(1, shown.size() - 2) + "'");
  consume();
  skipRun();
}

void Tokenizer::lexNumber() {
  std::string_view text = text_.substr(tokenStart_, skipRun() - tokenStart_);
  NumberSyntax syntax;
  if (std::string reason; !parseNumberSyntax(text, syntax, reason)) {
    fail(token_.location, "invalid number " + quote(text) + reason);
    return;
  }
  // from_chars takes no '+'; the grammar has already been checked.
  std::string_view digits = text[0] == '+' ? text.substr(1) : text;
  double value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range && underflows(syntax)) {
    value = text[0] == '-' ? -0.0 : 0.0;
  } else if (ec != std::errc() || end != digits.data() + digits.size() ||
             std::fabs(value) > std::numeric_limits<float>::max()) {
    // Values end up as floats: anything beyond float range would become infinite.
    fail(token_.location, "number " + quote(text) + " is out of range");
    return;
  }
  token_.kind = TokenKind::Number;
  token_.number = value;
}

void Tokenizer::lexString() {
  consume();  // the opening quote
  token_.string.clear();
  for (;;) {
    if (atEnd()) {
      fail(token_.location, "unterminated string: end of input before the closing '\"'");
      return;
    }
    char c = text_[pos_];
    if (c == '"') break;
    if (c == '\\') {
      lexEscape();
    } else {
      std::size_t start = pos_;
      consume();  // a CR LF pair stays in the string as written
      token_.string.append(text_.substr(start, pos_ - start));
    }
  }
  consume();  // the closing quote
  token_.kind = TokenKind::String;
}

void Tokenizer::lexEscape() {
  SourceLocation at = here();
  consume();            // the backslash
  if (atEnd()) return;  // reported as an unterminated string
  char c = text_[pos_];
  constexpr std::string_view escapes = "nrtbf\\\"";
  constexpr std::string_view decoded = "\n\r\t\b\f\\\"";
  if (std::size_t k = escapes.find(c); k != std::string_view::npos) {
    token_.string += decoded[k];
    consume();
  } else if (c >= '0' && c <= '7') {
    lexOctalEscape(at);
  } else if (isLineBreak(c)) {
    consume();  // a backslash before a line break continues the string (as in PostScript)
  } else {
    std::string shown = quote(text_.substr(pos_, 1));
    diag_.warning(at, "unknown escape sequence \"\\" + shown.substr(1, shown.size() - 2) +
                          "\" in a string: the backslash is ignored");
    std::size_t start = pos_;
    consume();
    token_.string.append(text_.substr(start, pos_ - start));
  }
}

void Tokenizer::lexOctalEscape(const SourceLocation& at) {
  std::size_t start = pos_;
  int value = 0;
  while (pos_ - start < 3 && !atEnd() && text_[pos_] >= '0' && text_[pos_] <= '7') {
    value = value * 8 + (text_[pos_] - '0');
    consume();
  }
  if (value > 0377) {
    fail(at, "octal escape \"\\" + std::string(text_.substr(start, pos_ - start)) +
                 "\" is out of range (at most \\377)");
    return;
  }
  token_.string += static_cast<char>(value);
}

}  // namespace reyes::rib
