#include "reyes/rib/source_location.h"

namespace reyes::rib {

std::string SourceLocation::str() const {
  std::string text = file ? file->name : std::string("<unknown>");
  if (line > 0) {
    // Appended piece by piece: `"literal" + std::string&&` trips GCC 12's bogus -Wrestrict.
    text += ':';
    text += std::to_string(line);
    text += ':';
    text += std::to_string(column);
  }
  return text;
}

int SourceFile::depth() const {
  int depth = 1;
  for (const SourceFile* f = this; f->includedFrom && f->includedFrom->file;
       f = f->includedFrom->file.get())
    ++depth;
  return depth;
}

}  // namespace reyes::rib
