// The per-frame screen bounds of a surface's box (waveiso/algebraic/screen_bounds.h).
#pragma once

#include "waveiso/algebraic/screen_bounds.h"
#include "waveiso/algebraic/surface.h"
#include "waveiso/render/camera.h"

namespace waveiso {

// The bounding rectangle of the box corners' images, one pixel wider on every side against
// rounding; the whole image when a corner is not in front of the eye (its image is unbounded).
ScreenBounds screen_bounds(const SurfaceView& surface, const CameraFrame& camera);

} // namespace waveiso
