#include "reyes/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace reyes {
namespace {

namespace fs = std::filesystem;

// A name beside `path` that no concurrent writer of the same path uses (process id and a counter
// within the process). The leading dot keeps it out of directory listings while it exists.
fs::path temporaryBeside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name(".");
  name += path.stem().string();
  name += ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  name += path.extension().string();
  return path.parent_path() / name;
}

}  // namespace

std::string writeFileAtomically(const std::string& path,
                                const std::function<std::string(const std::string&)>& write) {
  const fs::path temporary = temporaryBeside(path);
  std::error_code ignored;
  std::string why = write(temporary.string());
  if (why.empty() && std::rename(temporary.c_str(), path.c_str()) != 0) why = std::strerror(errno);
  if (why.empty()) return {};
  fs::remove(temporary, ignored);
  return "cannot write '" + path + "': " + why;
}

}  // namespace reyes
