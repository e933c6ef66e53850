#include "app/image_file.h"

#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "reyes/atomic_file.h"

namespace app {
namespace {

// The file format an image path asks for, from its extension: OIIO cannot infer it from the
// temporary name.
std::string formatOf(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  if (!extension.empty()) extension.erase(0, 1);
  return extension;
}

}  // namespace

std::string writeImageAtomically(const OIIO::ImageBuf& image, const std::string& path,
                                 OIIO::TypeDesc pixelType) {
  const std::string format = formatOf(path);
  if (format.empty()) return "cannot tell the image format of '" + path + "' (no extension)";
  auto probe = OIIO::ImageOutput::create(format);
  if (!probe) return "cannot write '" + path + "': no image format for '." + format + "' files";
  probe.reset();

  return reyes::writeFileAtomically(path, [&](const std::string& temporary) -> std::string {
    if (image.write(temporary, pixelType, format)) return {};
    return image.geterror();
  });
}

}  // namespace app
