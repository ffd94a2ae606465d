// Which pixels can see a surface's box: the image rectangle of the box's corners and its depth
// range, computed once per frame on the host (src/cpu/screen_bounds.h). Every surface method
// traces only the rays inside (a cull, not part of any intersection method), on every backend,
// and the frustum form [RS08] spans exactly this rectangle.
#pragma once

#include "waveiso/core/config.h"

namespace waveiso {

struct ScreenBounds {
  int col0 = 0, row0 = 0; // first pixel column and row whose centre ray may meet the box
  int cols = 0, rows = 0; // 0: the box is not in view (entirely behind the eye)
  double z_min = 0, z_max = 0; // depth range of the box corners along the forward axis

  WAVEISO_HD bool covers(int r, int c) const { return r >= row0 && r < row0 + rows && c >= col0 && c < col0 + cols; }
};

} // namespace waveiso
