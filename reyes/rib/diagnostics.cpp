#include "reyes/rib/diagnostics.h"

namespace reyes::rib {

namespace {

void appendEscaped(std::string& out, char c) {
  static constexpr char hex[] = "0123456789abcdef";
  auto byte = static_cast<unsigned char>(c);
  switch (c) {
    case '"':
      out += "\\\"";
      return;
    case '\\':
      out += "\\\\";
      return;
    case '\n':
      out += "\\n";
      return;
    case '\r':
      out += "\\r";
      return;
    case '\t':
      out += "\\t";
      return;
  }
  // Non-ASCII bytes too: garbage input must not reach the terminal raw.
  if (byte < 0x20 || byte >= 0x7f) {
    out += "\\x";
    out += hex[byte >> 4];
    out += hex[byte & 15];
  } else {
    out += c;
  }
}

}  // namespace

std::string quote(std::string_view text) {
  constexpr std::size_t maxShown = 40;
  std::string out = "\"";
  for (char c : text.substr(0, maxShown))
    appendEscaped(out, c);
  out += text.size() > maxShown ? "\"..." : "\"";
  return out;
}

std::string Diagnostic::str() const {
  std::string text = location.str() + (severity == Severity::Error ? ": error: " : ": warning: ");
  text += message;
  for (const SourceFile* file = location.file.get(); file && file->includedFrom;
       file = file->includedFrom->file.get())
    text += "\n  included from " + file->includedFrom->str();
  return text;
}

void Diagnostics::error(const SourceLocation& location, std::string message) {
  report(Severity::Error, location, std::move(message));
}

void Diagnostics::warning(const SourceLocation& location, std::string message) {
  report(Severity::Warning, location, std::move(message));
}

void Diagnostics::report(Severity severity, const SourceLocation& location, std::string message) {
  std::lock_guard lock(mutex_);
  int& count = severity == Severity::Error ? errors_ : warnings_;
  if (++count > limit_) return;
  Diagnostic diagnostic{severity, location, std::move(message)};
  if (echo_) *echo_ << diagnostic.str() << '\n';
  messages_.push_back(std::move(diagnostic));
}

int Diagnostics::errorCount() const {
  std::lock_guard lock(mutex_);
  return errors_;
}

int Diagnostics::warningCount() const {
  std::lock_guard lock(mutex_);
  return warnings_;
}

void Diagnostics::setLimit(int limit) {
  std::lock_guard lock(mutex_);
  limit_ = limit;
}

bool Diagnostics::errorLimitReached() const {
  std::lock_guard lock(mutex_);
  return errors_ >= limit_;
}

std::vector<Diagnostic> Diagnostics::messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

std::string Diagnostics::str() const {
  std::lock_guard lock(mutex_);
  std::string text;
  for (const Diagnostic& diagnostic : messages_)
    text += diagnostic.str() + '\n';
  return text;
}

}  // namespace reyes::rib
