// The --stats JSON of `render` (interface.md, section 5).
#pragma once

#include <string>

#include "reyes/renderer.h"

namespace app {

struct PhaseSeconds {
  double parse = 0, write = 0;
};

// The JSON object; bvh_build and dice/shade/hide/filter come from the render statistics (the
// last four summed over threads).
std::string renderStatsJson(const reyes::RenderStats& stats, const PhaseSeconds& phases,
                            double wallSeconds);

// Peak resident memory of this process so far.
long long peakResidentBytes();

}  // namespace app
