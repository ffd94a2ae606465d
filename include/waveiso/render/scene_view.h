// What a renderer reads of a scene (DESIGN §4): views of the coefficient grid and its octree,
// and the cell counts, passed by value to every tile and kernel (its pointers point into the
// Volume and Octree, or into the device copy of the scene blob: src/core/scene_blob.h); and the
// volume's box in cell space, which every ray is clipped to before its octree walk.
#pragma once

#include "waveiso/accel/octree.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

struct SceneView {
  CoefficientGrid grid;
  OctreeView tree; // built for the same degree as the trace
  int cells[3];    // cell_count<D>(n) per axis
};

namespace detail {

// Clip the ray to the volume's box in cell space: [shift, n - 1 + shift] per axis.
template <int D>
WAVEISO_HD WAVEISO_INLINE bool clip_to_box(const SceneView& s, Vec3<float> o, Vec3<float> d, float& t_min,
                                   float& t_max) {
  const float shift = float(kCellShift<D>);
  for (int a = 0; a < 3; ++a) {
    const float lo = shift, hi = float(s.grid.n[a] - 1) + shift;
    if (d[a] == 0.0f) {
      if (o[a] < lo || o[a] > hi) return false;
      continue;
    }
    float ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) {
      const float x = ta;
      ta = tb;
      tb = x;
    }
    t_min = max_value(t_min, ta);
    t_max = min_value(t_max, tb);
  }
  return t_min <= t_max;
}

} // namespace detail

} // namespace waveiso
