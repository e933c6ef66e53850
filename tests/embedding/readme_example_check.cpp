// Checks that a README's code example is the source it says it is: every paragraph of the
// first ```cpp block after a heading must appear, line by line and in one piece, in the source
// (leading indentation aside, since the README shows function bodies unindented).
//   readme_example_check README.md "### Embedding the BSDF" embed_hair_bsdf.cpp
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> readLines(const char* path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

std::string dedented(const std::string& line) {
  const size_t start = line.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : line.substr(start);
}

// The first ```cpp block after `heading`, split at blank lines, each line dedented.
std::vector<std::string> exampleParagraphs(const std::vector<std::string>& readme,
                                           const std::string& heading) {
  size_t i = 0;
  while (i < readme.size() && readme[i] != heading)
    ++i;
  while (i < readme.size() && readme[i] != "```cpp")
    ++i;
  std::vector<std::string> paragraphs(1);
  for (++i; i < readme.size() && readme[i] != "```"; ++i) {
    if (readme[i].empty()) {
      if (!paragraphs.back().empty()) paragraphs.emplace_back();
      continue;
    }
    paragraphs.back() += dedented(readme[i]) + '\n';
  }
  if (paragraphs.back().empty()) paragraphs.pop_back();
  return paragraphs;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: readme_example_check README HEADING SOURCE\n");
    return 2;
  }
  const std::vector<std::string> paragraphs = exampleParagraphs(readLines(argv[1]), argv[2]);
  if (paragraphs.empty()) {
    std::fprintf(stderr, "%s: no ```cpp block after \"%s\"\n", argv[1], argv[2]);
    return 1;
  }
  std::string source;
  for (const std::string& line : readLines(argv[3]))
    source += dedented(line) + '\n';
  int missing = 0;
  for (const std::string& paragraph : paragraphs)
    if (source.find(paragraph) == std::string::npos) {
      std::fprintf(stderr, "%s: this part of the example under \"%s\" is not in %s:\n%s\n", argv[1],
                   argv[2], argv[3], paragraph.c_str());
      ++missing;
    }
  return missing == 0 ? 0 : 1;
}
