// One pixel of a surface Frame from the shared per-pixel code (waveiso/algebraic/surface_pixel.h,
// which computes depth, normal and colour by the volume renderers' rules), and level 0 on a hit
// (a surface has no wavelet levels).
#pragma once

#include <cstdint>

#include "render.h"
#include "waveiso/algebraic/surface_pixel.h"

namespace waveiso::cpu {

// Pixel px (row-major index) of f.
inline void store_pixel(Frame& f, std::int64_t px, const SurfacePixel& p) {
  f.depth[px] = p.value.depth;
  for (int k = 0; k < 3; ++k) f.normal[3 * px + k] = p.value.normal[k];
  for (int k = 0; k < 4; ++k) f.rgba[4 * px + k] = p.value.rgba[k];
  f.level[px] = p.hit ? 0 : kNoLevel;
}

} // namespace waveiso::cpu
