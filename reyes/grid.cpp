#include "reyes/grid.h"

namespace reyes {

void ShadingGrid::resize(size_t count) {
  P.resize(count);
  Cs.resize(count);
  Os.resize(count);
  if (kind == GridKind::CurveStrip) {
    T.resize(count);
    side.resize(count);
    width.resize(count);
    strandId.resize(count);
  } else {
    N.resize(count);
  }
}

Bound3 ShadingGrid::bound() const {
  Bound3 b;
  for (size_t i = 0; i < P.size(); ++i) {
    if (kind == GridKind::CurveStrip) {
      const Vec3 half = side[i] * (0.5f * width[i]);
      b.extend(P[i] + half);
      b.extend(P[i] - half);
    } else {
      b.extend(P[i]);
    }
  }
  return b;
}

}  // namespace reyes
