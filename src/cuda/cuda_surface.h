// The CUDA renderer of single algebraic surfaces (paper §4.1): the CPU surface renderer's inputs
// and SurfaceFrame (src/cpu/surface_render.h), one thread per pixel in 8×8 tiles, each running
// the CPU's per-pixel code (waveiso/algebraic/surface_pixel.h). Plain C++, no CUDA types; builds
// without CUDA get the same interface from cuda_unavailable.cpp, throwing BackendUnavailable.
//
// The surface's coefficient table (a pointer-free SurfaceView) is uploaded when a render gets a
// surface other than the last one's; per frame, the host computes the screen bounds and (for the
// frustum form) the frustum form's tables, as the CPU renderer does, and uploads the tables.
#pragma once

#include <memory>

#include "../core/surface.h"
#include "../cpu/surface_render.h"
#include "cuda_backend.h"

namespace waveiso {

class CudaSurfaceRenderer {
 public:
  static constexpr int kBlockX = 8, kBlockY = 8; // pixels per thread block (tile)

  CudaSurfaceRenderer();
  ~CudaSurfaceRenderer();
  CudaSurfaceRenderer(const CudaSurfaceRenderer&) = delete;
  CudaSurfaceRenderer& operator=(const CudaSurfaceRenderer&) = delete;

  // One frame: std::invalid_argument for bad inputs (begin_surface_frame, checked first), then
  // BackendUnavailable without a usable device, or for a root finder this build has no surface
  // kernels for (CudaStatus::all_surface_finders). The frame's setup_ms covers the host's
  // per-frame precomputation and its uploads (the surface's too when it changed), render_ms the
  // whole frame; `timings` gets the kernel's time and the download's.
  SurfaceFrame render(const AlgebraicSurface& surface, const Camera& camera, const SurfaceSettings& settings,
                      CudaTimings* timings = nullptr);

  struct Impl; // device buffers (defined where CUDA is)

 private:
  std::unique_ptr<Impl> impl_;
};

} // namespace waveiso
