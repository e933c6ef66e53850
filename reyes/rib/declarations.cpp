#include "reyes/rib/declarations.h"

#include <array>
#include <charconv>
#include <utility>
#include <vector>

#include "reyes/rib/diagnostics.h"

namespace reyes::rib {

namespace {

constexpr std::array<std::pair<std::string_view, StorageClass>, 6> classNames{{
    {"constant", StorageClass::Constant},
    {"uniform", StorageClass::Uniform},
    {"varying", StorageClass::Varying},
    {"vertex", StorageClass::Vertex},
    {"facevarying", StorageClass::FaceVarying},
    {"facevertex", StorageClass::FaceVertex},
}};

constexpr std::array<std::pair<std::string_view, ParamType>, 10> typeNames{{
    {"float", ParamType::Float},
    {"integer", ParamType::Integer},
    {"int", ParamType::Integer},
    {"string", ParamType::String},
    {"color", ParamType::Color},
    {"point", ParamType::Point},
    {"vector", ParamType::Vector},
    {"normal", ParamType::Normal},
    {"hpoint", ParamType::HPoint},
    {"matrix", ParamType::Matrix},
}};

// RISpec 3.2's standard primitive variables and standard shader parameters, plus the option
// names interface.md uses without a type.
constexpr std::pair<std::string_view, std::string_view> standardDeclarations[] = {
    // Primitive variables.
    {"P", "vertex point"},
    {"Pz", "vertex float"},
    {"Pw", "vertex hpoint"},
    {"N", "varying normal"},
    {"Ng", "varying normal"},
    {"Np", "uniform normal"},
    {"Cs", "varying color"},
    {"Os", "varying color"},
    {"s", "varying float"},
    {"t", "varying float"},
    {"st", "varying float[2]"},
    {"width", "varying float"},
    {"constantwidth", "constant float"},
    // Standard shader parameters.
    {"Ka", "uniform float"},
    {"Kd", "uniform float"},
    {"Ks", "uniform float"},
    {"Kr", "uniform float"},
    {"roughness", "uniform float"},
    {"specularcolor", "uniform color"},
    {"texturename", "uniform string"},
    {"intensity", "uniform float"},
    {"lightcolor", "uniform color"},
    {"from", "uniform point"},
    {"to", "uniform point"},
    {"coneangle", "uniform float"},
    {"conedeltaangle", "uniform float"},
    {"beamdistribution", "uniform float"},
    {"mindistance", "uniform float"},
    {"maxdistance", "uniform float"},
    {"distance", "uniform float"},
    {"background", "uniform color"},
    {"amplitude", "uniform float"},
    // Projection.
    {"fov", "uniform float"},
    // Options.
    {"bucketsize", "uniform integer[2]"},
    {"gridsize", "uniform integer"},
    {"eyesplits", "uniform integer"},
    {"othreshold", "uniform color"},
    {"zthreshold", "uniform color"},
    {"texturememory", "uniform integer"},
    {"shader", "uniform string"},
    {"texture", "uniform string"},
    {"archive", "uniform string"},
    {"procedural", "uniform string"},
};

template <typename T, std::size_t N>
std::optional<T> lookup(const std::array<std::pair<std::string_view, T>, N>& names,
                        std::string_view word) {
  for (const auto& [name, value] : names)
    if (name == word) return value;
  return std::nullopt;
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

// Splits a declaration into words, with '[' and ']' as words of their own.
std::vector<std::string_view> splitWords(std::string_view text) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < text.size()) {
    if (isSpace(text[i])) {
      ++i;
    } else if (text[i] == '[' || text[i] == ']') {
      words.push_back(text.substr(i++, 1));
    } else {
      std::size_t start = i;
      while (i < text.size() && !isSpace(text[i]) && text[i] != '[' && text[i] != ']')
        ++i;
      words.push_back(text.substr(start, i - start));
    }
  }
  return words;
}

// "[class] [type] ['[' n ']'] [name]", each part optional.
struct DeclarationParts {
  std::optional<StorageClass> storageClass;
  std::optional<ParamType> type;
  int arraySize = 1;
  std::string_view name;
};

std::optional<int> parseArraySize(std::string_view word) {
  int size = 0;
  auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), size);
  if (ec != std::errc() || end != word.data() + word.size() || size < 1 || size > maxArraySize)
    return std::nullopt;
  return size;
}

// Parses the parts; on failure returns false and says why in `error`.
bool parseParts(std::string_view text, DeclarationParts& parts, std::string& error) {
  std::vector<std::string_view> words = splitWords(text);
  std::size_t i = 0;
  auto next = [&] { return i < words.size() ? words[i] : std::string_view(); };
  if ((parts.storageClass = lookup(classNames, next()))) ++i;
  if ((parts.type = lookup(typeNames, next()))) ++i;
  if (next() == "[") {
    if (!parts.type) {
      error = "an array size needs a type";
      return false;
    }
    std::optional<int> size = i + 1 < words.size() ? parseArraySize(words[i + 1]) : std::nullopt;
    if (!size) {
      error = "array size must be an integer from 1 to " + std::to_string(maxArraySize);
      return false;
    }
    if (i + 2 >= words.size() || words[i + 2] != "]") {
      error = "missing ']' after the array size";
      return false;
    }
    parts.arraySize = *size;
    i += 3;
  }
  if (i < words.size() && words[i] != "[" && words[i] != "]") parts.name = words[i++];
  if (i < words.size()) {
    // One word too many after an untyped name: that "name" was a misspelt type.
    bool misspeltType = !parts.type && !parts.name.empty() && words.size() - i == 1;
    error = misspeltType ? "unknown type " + quote(words[i - 1]) : "unexpected " + quote(words[i]);
    return false;
  }
  return true;
}

}  // namespace

std::string_view toString(StorageClass storageClass) {
  for (const auto& [name, value] : classNames)
    if (value == storageClass) return name;
  return "?";
}

std::string_view toString(ParamType type) {
  for (const auto& [name, value] : typeNames)
    if (value == type) return name;
  return "?";
}

int componentCount(ParamType type) {
  switch (type) {
    case ParamType::Color:
    case ParamType::Point:
    case ParamType::Vector:
    case ParamType::Normal:
      return 3;
    case ParamType::HPoint:
      return 4;
    case ParamType::Matrix:
      return 16;
    default:
      return 1;
  }
}

std::string Declaration::typeString() const {
  std::string text = std::string(toString(storageClass)) + " " + std::string(toString(type));
  if (arraySize != 1) {
    text += '[';
    text += std::to_string(arraySize);
    text += ']';
  }
  return text;
}

DeclarationTable::DeclarationTable() {
  std::string error;
  for (const auto& [name, declaration] : standardDeclarations)
    declare(*parseDeclare(name, declaration, error));
}

const Declaration* DeclarationTable::find(std::string_view name) const {
  auto it = declarations_.find(name);
  return it == declarations_.end() ? nullptr : &it->second;
}

void DeclarationTable::declare(Declaration declaration) {
  std::string name = declaration.name;
  declarations_.insert_or_assign(std::move(name), std::move(declaration));
}

std::optional<Declaration> resolveParameterToken(std::string_view token,
                                                 const DeclarationTable& table,
                                                 std::string& error) {
  DeclarationParts parts;
  if (!parseParts(token, parts, error)) {
    error = "invalid parameter declaration " + quote(token) + ": " + error;
    return std::nullopt;
  }
  if (parts.name.empty()) {
    error = "invalid parameter declaration " + quote(token) + ": missing name";
    return std::nullopt;
  }
  const Declaration* declared = table.find(parts.name);
  if (!parts.type) {
    if (!declared) {
      error = parts.storageClass ? "invalid parameter declaration " + quote(token) +
                                       ": no type, and " + quote(parts.name) + " is not declared"
                                 : "undeclared parameter " + quote(parts.name) +
                                       " (give its type inline, as \"TYPE " +
                                       std::string(parts.name) + "\", or Declare it)";
      return std::nullopt;
    }
    Declaration resolved = *declared;
    if (parts.storageClass) resolved.storageClass = *parts.storageClass;
    return resolved;
  }
  StorageClass storageClass = StorageClass::Uniform;
  if (parts.storageClass) {
    storageClass = *parts.storageClass;
  } else if (declared && declared->type == *parts.type) {
    storageClass = declared->storageClass;
  }
  return Declaration{std::string(parts.name), storageClass, *parts.type, parts.arraySize};
}

std::optional<Declaration> parseDeclare(std::string_view name, std::string_view declaration,
                                        std::string& error) {
  if (name.empty() || splitWords(name).size() != 1) {
    error = "invalid name " + quote(name) + " in Declare";
    return std::nullopt;
  }
  DeclarationParts parts;
  bool parsed = parseParts(declaration, parts, error);
  if (parsed && !parts.name.empty()) {
    error = (parts.type ? "unexpected " : "unknown type ") + quote(parts.name);
    parsed = false;
  } else if (parsed && !parts.type) {
    error = "missing type";
    parsed = false;
  }
  if (!parsed) {
    error = "invalid declaration " + quote(declaration) + " for " + quote(name) + ": " + error;
    return std::nullopt;
  }
  return Declaration{std::string(name), parts.storageClass.value_or(StorageClass::Uniform),
                     *parts.type, parts.arraySize};
}

}  // namespace reyes::rib
