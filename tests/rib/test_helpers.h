// Shared helpers for the RIB front-end tests.
#pragma once

#include "tests/temp_dir.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "reyes/rib/source_location.h"

namespace reyes::rib::test {

inline std::shared_ptr<const SourceFile> sourceNamed(std::string_view name) {
  auto file = std::make_shared<SourceFile>();
  file->name = std::string(name);
  return file;
}

// A fresh directory for archive files, removed with its contents at the end of the test.
using TempDir = ::tests::TempDir;

}  // namespace reyes::rib::test
