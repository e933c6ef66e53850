// Turns recorded light requests (LightDeclaration) into the shading library's lights, in camera
// space (interface.md, "Lights").
//
// Parameters take their interface.md defaults. A parameter of the wrong type or count, or with
// a non-finite value, is an error at its own position and keeps the default; a negative
// intensity or colour component is a warning and becomes 0; a parameter the light does not
// take is a warning and is ignored. Nothing non-finite reaches a light.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "reyes/rib/diagnostics.h"
#include "reyes/scene.h"
#include "shading/lights.h"

namespace reyes {

// Texture images larger than this are refused: the map and its sampling tables take about
// 20 bytes a texel. 2^27 is a 16k x 8k lat-long map.
constexpr int64_t kMaxEnvironmentTexels = int64_t{1} << 27;

// Reads a lat-long map with OpenImageIO: subimage 0, MIP level 0, the data window, as float.
// Colour is the channels named R, G and B when all three exist, otherwise the first three
// channels; an image with fewer than three channels is grey (its first channel). Nothing when
// the file cannot be opened or read or is too large, with the reason in `error`.
std::optional<shading::LatLongImage> readLatLongImage(const std::string& path, std::string* error);

// A "distantlight", "pointlight" or "envlight" LightSource. Nothing (nullptr) for an area light,
// an unknown light (the scene builder has warned about it) or an error that leaves the light
// undefined, which is reported: a distant light whose "from" and "to" coincide, or an envlight
// whose "texturename" cannot be read (an error at the declaration; the light is dropped rather
// than lighting the scene with a constant it did not ask for). A relative "texturename" is
// relative to the directory of the file that declared the light, as ReadArchive paths are.
std::unique_ptr<shading::Light> makeLight(const LightDeclaration& light, rib::Diagnostics& diag);

// Reads the parameters once per declaration, so that its messages appear once however many
// shapes it has.
AreaLightParams areaLightParams(const LightDeclaration& light, rib::Diagnostics& diag);
// One light per shape; `object` is the ray-traced object of the shape (Light::object()).
std::unique_ptr<shading::AreaLight> makeAreaLight(const AreaLightParams& params,
                                                  shading::AreaLightShape shape, uint32_t object);

}  // namespace reyes
