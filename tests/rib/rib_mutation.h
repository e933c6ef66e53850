// Random mutation of RIB text for the fuzz tests: the parser's (tests/rib) and the whole
// renderer's (tests/render). Deterministic: a fixed seed and our own draws, so a failing input
// is reproduced by rerunning the test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <string_view>

namespace tests {

// Draws from a fixed sequence: std::uniform_int_distribution differs between libraries.
class Draw {
 public:
  explicit Draw(std::uint32_t seed) : engine_(seed) {}
  std::size_t below(std::size_t n) { return n == 0 ? 0 : engine_() % n; }

 private:
  std::mt19937 engine_;
};

struct MutationSources {
  std::span<const std::string_view> corpus;     // valid inputs, spliced into each other
  std::span<const std::string_view> fragments;  // pieces that reach error paths anywhere
  std::span<const std::string_view> numbers;    // values that replace a number of the input
};

// Lines as RIB counts them: CR, LF and CRLF each end one.
inline int lineCount(std::string_view text) {
  int lines = 1;
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')))
      ++lines;
  return lines;
}

namespace detail {

inline bool isNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
}

// Replaces the first number at or after `at` (a run of number characters starting with a digit,
// a point or a sign) by `value`; the semantic checks behind the parser see counts, indices and
// sizes they were not written for.
inline void replaceNumber(std::string& text, std::size_t at, std::string_view value) {
  while (at < text.size() && !(isNumberChar(text[at]) && text[at] != 'e' && text[at] != 'E'))
    ++at;
  std::size_t end = at;
  while (end < text.size() && isNumberChar(text[end]))
    ++end;
  if (end > at) text.replace(at, end - at, value);
}

}  // namespace detail

inline std::string mutate(std::string text, Draw& draw, const MutationSources& sources) {
  const std::size_t mutations = 1 + draw.below(4);
  for (std::size_t m = 0; m < mutations; ++m) {
    const std::size_t at = draw.below(text.size() + 1);
    switch (draw.below(sources.numbers.empty() ? 6 : 8)) {
      case 0:  // overwrite a byte with any value
        if (at < text.size()) text[at] = static_cast<char>(draw.below(256));
        break;
      case 1:  // insert a fragment
        text.insert(at, sources.fragments[draw.below(sources.fragments.size())]);
        break;
      case 2:  // delete a few bytes
        text.erase(at, 1 + draw.below(12));
        break;
      case 3: {  // duplicate a stretch
        const std::string stretch = text.substr(at, draw.below(40));
        text.insert(at, stretch);
        break;
      }
      case 4: {  // splice in a stretch of another input
        const std::string_view other = sources.corpus[draw.below(sources.corpus.size())];
        const std::size_t from = draw.below(other.size());
        text.insert(at, other.substr(from, draw.below(80)));
        break;
      }
      case 5:  // truncate
        text.resize(at);
        break;
      default:  // replace a number (twice as likely as the others when there are numbers)
        detail::replaceNumber(text, at, sources.numbers[draw.below(sources.numbers.size())]);
        break;
    }
  }
  return text;
}

}  // namespace tests
