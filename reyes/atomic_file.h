// Writing files so that a failed or interrupted write never leaves a half-written file at the
// destination (interface.md, section 1): the content goes to a temporary file beside it, which is
// then renamed over the destination in one step.
#pragma once

#include <functional>
#include <string>

namespace reyes {

// Calls `write` with a temporary path in the destination's directory that keeps its extension
// (so that libraries choosing a format by extension pick the same one). `write` returns an empty
// string on success or why it failed. On success the temporary is renamed to `path`; on failure
// it is removed. Returns an empty string or "cannot write 'PATH': why".
std::string writeFileAtomically(const std::string& path,
                                const std::function<std::string(const std::string&)>& write);

}  // namespace reyes
