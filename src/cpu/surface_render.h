// The CPU renderer of single algebraic surfaces (paper §4.1): one ray per pixel over screen tiles
// on the thread pool, by our method or by the frustum form [RS08], into the volume renderer's
// Frame (same camera, depth, normal and shading conventions).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "../core/surface.h"
#include "render.h"
#include "thread_pool.h"
#include "waveiso/algebraic/compose_surface.h"
#include "waveiso/algebraic/surface_pixel.h"
#include "waveiso/render/camera.h"
#include "waveiso/render/shade.h"
#include "waveiso/roots/first_root.h"

namespace waveiso {

enum class SurfaceMethod { kExact, kFrustum };

// The composition of our method when none is asked for: kTensor where its degree 3D is the true
// degree d and D = 1 (tri-linear f), kHomogeneous elsewhere. Both give the same polynomial where
// 3D = d; kHomogeneous never has a higher degree (no degree elevation). Per frame, the dense SB2
// form of kTensor at D = 1 was the cheaper, kHomogeneous from D = 2 on (Figure 4 (b) at 768²:
// 1-9 % less in the tolerance mode, 1 % with fixed iterations, in two runs; bench/surface_bench,
// Figure 4 in BENCHMARKS.md).
inline SurfaceComposition default_composition(const SurfaceView& s) {
  return 3 * s.tensor_degree == s.degree && s.tensor_degree == 1 ? SurfaceComposition::kTensor
                                                                 : SurfaceComposition::kHomogeneous;
}

struct SurfaceSettings {
  SurfaceMethod method = SurfaceMethod::kExact;
  std::optional<SurfaceComposition> composition; // method kExact only; none: default_composition
  RootFinder root_finder = RootFinder::kLR81;
  // tolerance > 0 (the default): iterate until the finder's error estimate, in units of the ray's
  // segment in the box, is below it; 1e-6 is below float resolution of the depth. tolerance = 0:
  // a fixed iteration count, where iterations < 0 is the paper's Figure 4 setting, 6(N+1) for a
  // polynomial of degree N along the ray (capped at RootOptions::kMaxIterations).
  int iterations = -1;
  float tolerance = 1e-6f;
  Material material{};
};

// Root-finder iterations of the paper's Figure 4 for degree N: 6(N+1), capped.
inline int figure4_iterations(int degree) {
  const int n = 6 * (degree + 1);
  return n < RootOptions<float>::kMaxIterations ? n : RootOptions<float>::kMaxIterations;
}

struct SurfaceFrame {
  Frame frame;                 // render_ms covers the whole frame, setup included
  SurfaceComposition composition = SurfaceComposition::kHomogeneous; // used (method kExact)
  double setup_ms = 0;         // per-frame precomputation: screen bounds, the frustum form
  int degree = 0;              // degree of the ray polynomials solved
  int iterations = 0;          // fixed iteration count used (RootOptions::iterations)
  std::int64_t box_rays = 0;   // rays that meet the box
  std::int64_t root_iterations = 0; // root-finder iterations over all rays
};

// The input checks of every surface backend: std::invalid_argument for a degenerate camera, an
// image larger than kMaxImageSide per side, or a tolerance that is negative or not finite.
void check_surface_inputs(const Camera& camera, const SurfaceSettings& settings);

// What every surface backend does before a frame: the input checks, then the frame's
// composition, degree and iteration count, and its buffers allocated.
SurfaceFrame begin_surface_frame(const SurfaceView& s, const Camera& camera, const SurfaceSettings& settings);

// The frame's rays but for the frustum form's tables: the camera, the screen bounds of the box
// and the eye in box coordinates.
SurfaceRays surface_rays(const SurfaceView& s, const CameraFrame& camera);

class CpuSurfaceRenderer {
 public:
  explicit CpuSurfaceRenderer(int threads = 0);
  int threads() const { return pool_->size(); }
  // Throws std::invalid_argument for bad inputs (begin_surface_frame).
  SurfaceFrame render(const AlgebraicSurface& surface, const Camera& camera, const SurfaceSettings& settings);

 private:
  std::unique_ptr<ThreadPool> pool_;
};

} // namespace waveiso
