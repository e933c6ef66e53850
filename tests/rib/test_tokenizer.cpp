// The lexical rules of rib.md, one test each, and every tokenizer message with its position.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "reyes/rib/diagnostics.h"
#include "reyes/rib/tokenizer.h"
#include "test_helpers.h"

namespace reyes::rib {
namespace {

struct Lexed {
  TokenKind kind;
  std::string lexeme;
  int line, column;
  double number;
  std::string string;
};

std::vector<Lexed> lex(std::string_view text, Diagnostics& diag) {
  Tokenizer tokenizer(text, test::sourceNamed("t.rib"), diag);
  std::vector<Lexed> tokens;
  for (; tokenizer.current().kind != TokenKind::EndOfInput; tokenizer.advance()) {
    const Token& t = tokenizer.current();
    tokens.push_back(
        {t.kind, std::string(t.lexeme), t.location.line, t.location.column, t.number, t.string});
  }
  return tokens;
}

std::vector<Lexed> lexClean(std::string_view text) {
  Diagnostics diag;
  std::vector<Lexed> tokens = lex(text, diag);
  INFO(diag.str());
  CHECK(diag.errorCount() == 0);
  CHECK(diag.warningCount() == 0);
  return tokens;
}

// The messages for `text`, which must lex to exactly one token of `kind`.
std::string messagesFor(std::string_view text) {
  Diagnostics diag;
  lex(text, diag);
  return diag.str();
}

double numberOf(std::string_view text) {
  std::vector<Lexed> tokens = lexClean(text);
  REQUIRE(tokens.size() == 1);
  REQUIRE(tokens[0].kind == TokenKind::Number);
  return tokens[0].number;
}

std::string stringOf(std::string_view text) {
  std::vector<Lexed> tokens = lexClean(text);
  REQUIRE(tokens.size() == 1);
  REQUIRE(tokens[0].kind == TokenKind::String);
  return tokens[0].string;
}

TEST_CASE("tokens carry their kind and a 1-based line and column", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("Format 640 480 1\n  Display \"a.exr\" [1]");
  REQUIRE(tokens.size() == 9);
  CHECK(tokens[0].kind == TokenKind::Word);
  CHECK(tokens[0].lexeme == "Format");
  CHECK((tokens[0].line == 1 && tokens[0].column == 1));
  CHECK(tokens[1].kind == TokenKind::Number);
  CHECK((tokens[1].line == 1 && tokens[1].column == 8));
  CHECK((tokens[4].line == 2 && tokens[4].column == 3));  // Display
  CHECK(tokens[5].kind == TokenKind::String);
  CHECK(tokens[5].string == "a.exr");
  CHECK(tokens[5].lexeme == "\"a.exr\"");
  CHECK((tokens[5].line == 2 && tokens[5].column == 11));
  CHECK(tokens[6].kind == TokenKind::ArrayBegin);
  CHECK(tokens[7].kind == TokenKind::Number);
  CHECK(tokens[8].kind == TokenKind::ArrayEnd);
  CHECK(tokens[8].column == 21);
}

TEST_CASE("space and tab separate tokens", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean(" \tA\t\tB  C");
  REQUIRE(tokens.size() == 3);
  CHECK(tokens[0].column == 3);
  CHECK(tokens[1].column == 6);
  CHECK(tokens[2].column == 9);
}

TEST_CASE("CR, LF and CR LF each count as one line break", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("A\nB\rC\r\nD\n\rE\r\r\nF");
  REQUIRE(tokens.size() == 6);
  CHECK(tokens[0].line == 1);
  CHECK(tokens[1].line == 2);
  CHECK(tokens[2].line == 3);
  CHECK(tokens[3].line == 4);
  CHECK(tokens[4].line == 6);  // LF then CR: two breaks
  CHECK(tokens[5].line == 8);  // CR then CR LF: two breaks
  for (const Lexed& t : tokens)
    CHECK(t.column == 1);
}

TEST_CASE("line breaks inside strings are counted and kept as written", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("\"a\r\nb\rc\nd\" X");
  REQUIRE(tokens.size() == 2);
  CHECK(tokens[0].string == "a\r\nb\rc\nd");
  CHECK(tokens[1].line == 4);
  CHECK(tokens[1].column == 4);
}

TEST_CASE("'#' starts a comment that runs to the end of the line", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("A # B \"not a string\n#\r\nC#D\n## structural\nE");
  REQUIRE(tokens.size() == 3);
  CHECK(tokens[0].lexeme == "A");
  CHECK(tokens[1].lexeme == "C");
  CHECK((tokens[1].line == 3 && tokens[1].column == 1));
  CHECK(tokens[2].lexeme == "E");
  CHECK(tokens[2].line == 5);
}

TEST_CASE("'#' inside a string is part of the string", "[rib][tokenizer]") {
  CHECK(stringOf("\"a # b\"") == "a # b");
}

TEST_CASE("numbers: sign, digits, point and exponent are each optional", "[rib][tokenizer]") {
  CHECK(numberOf("1") == 1);
  CHECK(numberOf("1.") == 1);
  CHECK(numberOf(".5") == 0.5);
  CHECK(numberOf("-.5e-3") == Approx(-0.5e-3));
  CHECK(numberOf("+2") == 2);
  CHECK(numberOf("-0") == 0);
  CHECK(numberOf("1e3") == 1000);
  CHECK(numberOf("1E+3") == 1000);
  CHECK(numberOf("2.5e0") == 2.5);
  CHECK(numberOf("007") == 7);
}

TEST_CASE("numbers end at whitespace, quotes, brackets and comments", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("[1 2]3\"s\"4#c");
  REQUIRE(tokens.size() == 7);
  CHECK(tokens[1].number == 1);
  CHECK(tokens[2].number == 2);
  CHECK(tokens[3].kind == TokenKind::ArrayEnd);
  CHECK(tokens[4].number == 3);
  CHECK(tokens[5].string == "s");
  CHECK(tokens[6].number == 4);
}

TEST_CASE("a lone sign or point is an error", "[rib][tokenizer]") {
  CHECK(messagesFor("-") == "t.rib:1:1: error: invalid number \"-\": no digits\n");
  CHECK(messagesFor("  +") == "t.rib:1:3: error: invalid number \"+\": no digits\n");
  CHECK(messagesFor("\n.") == "t.rib:2:1: error: invalid number \".\": no digits\n");
  CHECK(messagesFor("-.") == "t.rib:1:1: error: invalid number \"-.\": no digits\n");
}

TEST_CASE("an exponent without digits is an error", "[rib][tokenizer]") {
  CHECK(messagesFor("1e") ==
        "t.rib:1:1: error: invalid number \"1e\": no digits in the exponent\n");
  CHECK(messagesFor("x 2.5E-") ==
        "t.rib:1:3: error: invalid number \"2.5E-\": no digits in the exponent\n");
}

TEST_CASE("a number followed by other characters is an error", "[rib][tokenizer]") {
  CHECK(messagesFor("1.2.3") == "t.rib:1:1: error: invalid number \"1.2.3\"\n");
  CHECK(messagesFor("12abc") == "t.rib:1:1: error: invalid number \"12abc\"\n");
  CHECK(messagesFor("1e5x") == "t.rib:1:1: error: invalid number \"1e5x\"\n");
  CHECK(messagesFor("--1") == "t.rib:1:1: error: invalid number \"--1\"\n");
}

TEST_CASE("an invalid number is one Invalid token", "[rib][tokenizer]") {
  Diagnostics diag;
  std::vector<Lexed> tokens = lex("1.2.3 4", diag);
  REQUIRE(tokens.size() == 2);
  CHECK(tokens[0].kind == TokenKind::Invalid);
  CHECK(tokens[0].lexeme == "1.2.3");
  CHECK(tokens[1].number == 4);
}

TEST_CASE("numbers beyond float range are errors", "[rib][tokenizer]") {
  CHECK(messagesFor("1e999") == "t.rib:1:1: error: number \"1e999\" is out of range\n");
  CHECK(messagesFor("-1e999") == "t.rib:1:1: error: number \"-1e999\" is out of range\n");
  CHECK(messagesFor("1e39") == "t.rib:1:1: error: number \"1e39\" is out of range\n");
  CHECK(messagesFor("1e99999999999999999999") ==
        "t.rib:1:1: error: number \"1e99999999999999999999\" is out of range\n");
  CHECK(numberOf("3.4e38") == Approx(3.4e38));
}

TEST_CASE("numbers too small for a double are zero", "[rib][tokenizer]") {
  CHECK(numberOf("1e-999") == 0);
  CHECK(numberOf("-0.0001e-400") == 0);
  CHECK(numberOf("1e-99999999999999999999") == 0);
}

TEST_CASE("string escapes: newline, return, tab, backspace, form feed, backslash, quote",
          "[rib][tokenizer]") {
  CHECK(stringOf(R"("a\nb\rc\td\be\ff\\g\"h")") == "a\nb\rc\td\be\ff\\g\"h");
}

TEST_CASE("octal escapes take one to three digits", "[rib][tokenizer]") {
  CHECK(stringOf(R"("\101\102C")") == "ABC");
  CHECK(stringOf(R"("\7x")") == "\7x");
  CHECK(stringOf(R"("\1234")") == "S4");
  CHECK(stringOf(R"("\0")") == std::string(1, '\0'));
  CHECK(stringOf(R"("\377")") == "\377");
}

TEST_CASE("an octal escape above 377 is an error", "[rib][tokenizer]") {
  Diagnostics diag;
  std::vector<Lexed> tokens = lex(R"(A "ab\777" B)", diag);
  CHECK(diag.str() == "t.rib:1:6: error: octal escape \"\\777\" is out of range (at most \\377)\n");
  REQUIRE(tokens.size() == 3);
  CHECK(tokens[1].kind == TokenKind::Invalid);
  CHECK(tokens[2].lexeme == "B");
}

TEST_CASE("an unknown escape is a warning and keeps the character", "[rib][tokenizer]") {
  Diagnostics diag;
  std::vector<Lexed> tokens = lex(R"("a\qb")", diag);
  CHECK(diag.str() ==
        "t.rib:1:3: warning: unknown escape sequence \"\\q\" in a string: the backslash is "
        "ignored\n");
  CHECK(diag.errorCount() == 0);
  REQUIRE(tokens.size() == 1);
  CHECK(tokens[0].string == "aqb");
}

TEST_CASE("a backslash before a line break continues the string", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("\"ab\\\r\ncd\" X");
  REQUIRE(tokens.size() == 2);
  CHECK(tokens[0].string == "abcd");
  CHECK((tokens[1].line == 2 && tokens[1].column == 5));
}

TEST_CASE("end of input inside a string is an error at the opening quote", "[rib][tokenizer]") {
  CHECK(messagesFor("A\n  \"abc\ndef") ==
        "t.rib:2:3: error: unterminated string: end of input before the closing '\"'\n");
  CHECK(messagesFor("\"abc\\") ==
        "t.rib:1:1: error: unterminated string: end of input before the closing '\"'\n");
}

TEST_CASE("brackets are tokens of their own", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("[[]]");
  REQUIRE(tokens.size() == 4);
  CHECK(tokens[0].kind == TokenKind::ArrayBegin);
  CHECK(tokens[1].kind == TokenKind::ArrayBegin);
  CHECK(tokens[2].kind == TokenKind::ArrayEnd);
  CHECK(tokens[3].kind == TokenKind::ArrayEnd);
  CHECK(tokens[3].column == 4);
}

TEST_CASE("bare words are letters, digits and underscores", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("WorldBegin version _x1 Sphere[");
  REQUIRE(tokens.size() == 5);
  CHECK(tokens[0].lexeme == "WorldBegin");
  CHECK(tokens[1].lexeme == "version");
  CHECK(tokens[2].lexeme == "_x1");
  CHECK(tokens[3].lexeme == "Sphere");
  CHECK(tokens[4].kind == TokenKind::ArrayBegin);
}

TEST_CASE("an unexpected character is an error", "[rib][tokenizer]") {
  CHECK(messagesFor("A {b} C") == "t.rib:1:3: error: unexpected character '{'\n");
  CHECK(messagesFor(std::string("A \x01 C", 5)) ==
        "t.rib:1:3: error: unexpected character '\\x01'\n");
  CHECK(messagesFor(std::string("\0", 1)) == "t.rib:1:1: error: unexpected character '\\x00'\n");
}

TEST_CASE("binary RIB is refused once, with its position", "[rib][tokenizer]") {
  Diagnostics diag;
  std::vector<Lexed> tokens = lex("WorldBegin\n  \x81\x02\xff\xfe Sphere", diag);
  CHECK(diag.str() == "t.rib:2:3: error: binary RIB is not supported\n");
  REQUIRE(tokens.size() == 2);
  CHECK(tokens[1].kind == TokenKind::Invalid);
}

TEST_CASE("bytes of 0200 and above are fine in strings and comments", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("# caf\xc3\xa9\n\"caf\xc3\xa9.exr\"");
  REQUIRE(tokens.size() == 1);
  CHECK(tokens[0].string == "caf\xc3\xa9.exr");
}

TEST_CASE("a UTF-8 byte order mark at the start is skipped", "[rib][tokenizer]") {
  std::vector<Lexed> tokens = lexClean("\xEF\xBB\xBFWorldBegin");
  REQUIRE(tokens.size() == 1);
  CHECK(tokens[0].column == 1);
}

TEST_CASE("skipToNextRequest stops at the next bare word", "[rib][tokenizer]") {
  Diagnostics diag;
  Tokenizer tokenizer("A 1 [2 \"x\"] ] B 3", test::sourceNamed("t.rib"), diag);
  tokenizer.skipToNextRequest();
  CHECK(tokenizer.current().lexeme == "A");  // already at a request
  tokenizer.advance();
  tokenizer.skipToNextRequest();
  CHECK(tokenizer.current().lexeme == "B");
  tokenizer.advance();
  tokenizer.skipToNextRequest();
  CHECK(tokenizer.current().kind == TokenKind::EndOfInput);
}

TEST_CASE("messages quote long or unprintable text safely", "[rib][diagnostics]") {
  CHECK(quote("abc") == "\"abc\"");
  CHECK(quote("a\"b\\c\n\t\x7f\xc3") == "\"a\\\"b\\\\c\\n\\t\\x7f\\xc3\"");
  CHECK(quote(std::string(50, 'x')) == "\"" + std::string(40, 'x') + "\"...");
}

TEST_CASE("token descriptions for messages", "[rib][tokenizer]") {
  Diagnostics diag;
  Tokenizer tokenizer("Word 1.50 \"s\" [ ]", test::sourceNamed("t.rib"), diag);
  std::vector<std::string> described;
  for (int i = 0; i < 6; ++i, tokenizer.advance())
    described.push_back(describe(tokenizer.current()));
  CHECK(described ==
        std::vector<std::string>{"Word", "1.50", "\"s\"", "'['", "']'", "end of input"});
}

}  // namespace
}  // namespace reyes::rib
