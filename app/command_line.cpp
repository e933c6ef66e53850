#include "app/command_line.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace app {
namespace {

// "-5" and "-.5" are values, not options: angles are often negative.
bool looksLikeOption(std::string_view word) {
  if (word.size() < 2 || word[0] != '-') return false;
  const char next = word[1];
  return !(std::isdigit(static_cast<unsigned char>(next)) || next == '.');
}

const OptionSpec* findSpec(std::span<const OptionSpec> specs, std::string_view word) {
  for (const OptionSpec& spec : specs)
    if (word == spec.name || (!spec.alias.empty() && word == spec.alias)) return &spec;
  return nullptr;
}

std::string quoted(std::string_view text) {
  std::string q(1, '\'');
  q.append(text).push_back('\'');
  return q;
}

}  // namespace

std::optional<double> parseFiniteNumber(std::string_view text, std::string& error) {
  double value = 0;
  const char* end = text.data() + text.size();
  // from_chars rejects a leading '+', which people write; skip one.
  const char* begin = text.data() + (text.starts_with('+') ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != end) {
    error = "expected a number, got " + quoted(text);
    return std::nullopt;
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    error = quoted(text) + " is not a finite number";
    return std::nullopt;
  }
  return value;
}

std::optional<int64_t> parseInteger(std::string_view text, int64_t min, int64_t max,
                                    std::string& error) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  const char* begin = text.data() + (text.starts_with('+') ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != end) {
    error = "expected an integer, got " + quoted(text);
    return std::nullopt;
  }
  if (ec == std::errc::result_out_of_range || value < min || value > max) {
    error = quoted(text) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
            "]";
    return std::nullopt;
  }
  return value;
}

ParsedOptions parseOptions(std::span<const std::string> args, std::span<const OptionSpec> specs) {
  ParsedOptions parsed;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string_view word = args[i];
    if (word == "--") {
      parsed.positional_.insert(parsed.positional_.end(), args.begin() + i + 1, args.end());
      break;
    }
    if (!looksLikeOption(word)) {
      parsed.positional_.emplace_back(word);
      continue;
    }
    // "--name=value" is accepted for options that take one value.
    std::optional<std::string_view> inlineValue;
    if (const size_t eq = word.find('='); word.starts_with("--") && eq != std::string_view::npos) {
      inlineValue = word.substr(eq + 1);
      word = word.substr(0, eq);
    }
    const OptionSpec* spec = findSpec(specs, word);
    if (!spec) throw UsageError("unknown option " + quoted(word));

    std::vector<std::string> values;
    if (inlineValue) {
      if (spec->valueCount != 1)
        throw UsageError("option " + std::string(spec->name) + " does not take '=value'");
      values.emplace_back(*inlineValue);
    } else {
      for (int k = 0; k < spec->valueCount; ++k) {
        if (++i == args.size()) {
          throw UsageError(
              "option " + std::string(spec->name) + " needs " +
              (spec->valueCount == 1 ? "a value" : std::to_string(spec->valueCount) + " values") +
              " (" + std::string(spec->valueNames) + ")");
        }
        values.push_back(args[i]);
      }
    }
    parsed.values_[std::string(spec->name)] = std::move(values);
  }
  return parsed;
}

std::span<const std::string> ParsedOptions::values(std::string_view name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return {};
  return it->second;
}

const std::string& ParsedOptions::single(std::string_view name) const {
  const auto it = values_.find(name);
  if (it == values_.end() || it->second.empty())
    throw UsageError("missing required option " + std::string(name));
  return it->second.front();
}

std::string ParsedOptions::text(std::string_view name, std::string_view fallback) const {
  return has(name) ? single(name) : std::string(fallback);
}

std::string ParsedOptions::requiredText(std::string_view name) const {
  return single(name);
}

double ParsedOptions::number(std::string_view name, double fallback) const {
  return has(name) ? requiredNumber(name) : fallback;
}

double ParsedOptions::requiredNumber(std::string_view name) const {
  std::string error;
  const std::optional<double> value = parseFiniteNumber(single(name), error);
  if (!value) throw UsageError("option " + std::string(name) + ": " + error);
  return *value;
}

int64_t ParsedOptions::integer(std::string_view name, int64_t fallback, int64_t min,
                               int64_t max) const {
  return has(name) ? requiredInteger(name, min, max) : fallback;
}

int64_t ParsedOptions::requiredInteger(std::string_view name, int64_t min, int64_t max) const {
  std::string error;
  const std::optional<int64_t> value = parseInteger(single(name), min, max, error);
  if (!value) throw UsageError("option " + std::string(name) + ": " + error);
  return *value;
}

std::string ParsedOptions::choice(std::string_view name,
                                  std::initializer_list<std::string_view> choices,
                                  std::string_view fallback) const {
  if (!has(name)) return std::string(fallback);
  const std::string& value = single(name);
  if (std::find(choices.begin(), choices.end(), value) != choices.end()) return value;
  std::string list;
  for (std::string_view c : choices)
    list += (list.empty() ? "" : ", ") + std::string(c);
  throw UsageError("option " + std::string(name) + ": expected one of " + list + ", got " +
                   quoted(value));
}

std::string formatOptionHelp(std::span<const OptionSpec> specs) {
  std::vector<std::string> usages;
  size_t width = 0;
  for (const OptionSpec& spec : specs) {
    std::string usage = spec.alias.empty()
                            ? std::string(spec.name)
                            : std::string(spec.alias) + ", " + std::string(spec.name);
    if (spec.valueCount > 0) usage.append(" ").append(spec.valueNames);
    width = std::max(width, usage.size());
    usages.push_back(std::move(usage));
  }
  std::string text;
  for (size_t k = 0; k < specs.size(); ++k) {
    text += "  " + usages[k] + std::string(width - usages[k].size() + 2, ' ');
    // Continuation lines of a multi-line help text stay in the second column.
    std::string_view help = specs[k].help;
    for (size_t nl; (nl = help.find('\n')) != std::string_view::npos; help.remove_prefix(nl + 1))
      text += std::string(help.substr(0, nl)) + "\n" + std::string(width + 4, ' ');
    text += std::string(help) + "\n";
  }
  return text;
}

}  // namespace app
