// Positions in RIB input: FILE:LINE:COL plus the chain of ReadArchive requests that led there.
#pragma once

#include <memory>
#include <optional>
#include <string>

namespace reyes::rib {

struct SourceFile;

// A position in a RIB file or string. Lines and columns are 1-based; columns count bytes.
// Line 0 means "the file as a whole" (for example, a file that cannot be opened).
struct SourceLocation {
  // Shared so that a location stays valid after the parser is gone: renderers keep locations
  // to report problems found while rendering.
  std::shared_ptr<const SourceFile> file;
  int line = 0;
  int column = 0;

  // "FILE:LINE:COL", or "FILE" when line is 0.
  std::string str() const;
};

// One input: a file read from disk, or a string parsed under a given source name.
struct SourceFile {
  std::string name;           // as shown in messages: the path as resolved, or the source name
  std::string canonicalPath;  // identity for archive cycle detection; empty for strings
  std::optional<SourceLocation> includedFrom;  // the ReadArchive or Procedural that read it

  // Number of files in the include chain, this one included.
  int depth() const;
};

}  // namespace reyes::rib
