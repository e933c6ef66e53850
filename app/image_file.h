// Writing images so that a failed or interrupted write never leaves a half-written file at the
// output path (interface.md, section 1): the image goes to a temporary file in the same directory,
// which is then renamed over the destination.
#pragma once

#include <string>

#include <OpenImageIO/imagebuf.h>

namespace app {

// Writes `image` to `path` in the format its extension names, converted to `pixelType`
// (e.g. UINT8 for PNG). Returns an empty string on success, or why it failed.
std::string writeImageAtomically(const OIIO::ImageBuf& image, const std::string& path,
                                 OIIO::TypeDesc pixelType);

}  // namespace app
