// The look-development chart of `hairbsdf plot`: the hair BSDF's lobes at one view, as a
// longitudinal slice (against theta_i) and an azimuthal slice (against phi), on a log scale.
#pragma once

#include <cstdint>
#include <string>

#include <OpenImageIO/imagebuf.h>

#include "hair/hair_bsdf.h"
#include "shading/color.h"

namespace app {

// Debian's fonts-dejavu-core.
inline constexpr const char* kChartFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct LobePlotSettings {
  float thetaO = 0, phiO = 0;  // the view, degrees in the fibre frame
  shading::Color cs{1, 1, 1};  // the point's surface colour
  uint32_t strandId = 0;       // picks the glint position
  int width = 1600, height = 760;
  std::string fontPath = kChartFont;  // without it the chart is drawn without any text
};

// The chart as an RGB image with display-referred (sRGB-encoded) values in [0, 1].
OIIO::ImageBuf drawLobePlot(const hair::HairBsdf& bsdf, const LobePlotSettings& settings);

}  // namespace app
