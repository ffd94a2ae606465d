#include "surface_render.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum_form.h"
#include "surface_kernel.h"

namespace waveiso {

CpuSurfaceRenderer::CpuSurfaceRenderer(int threads) : pool_(std::make_unique<ThreadPool>(threads)) {}

void check_surface_inputs(const Camera& camera, const SurfaceSettings& settings) {
  check_camera(camera);
  if (!(std::isfinite(settings.tolerance) && settings.tolerance >= 0.0f))
    throw std::invalid_argument("tolerance must be finite and >= 0");
}

SurfaceFrame begin_surface_frame(const SurfaceView& s, const Camera& camera, const SurfaceSettings& settings) {
  check_surface_inputs(camera, settings);
  SurfaceFrame out;
  out.composition = settings.composition.value_or(default_composition(s));
  out.degree = settings.method == SurfaceMethod::kFrustum ? s.degree : composed_degree(out.composition, s);
  out.iterations = settings.iterations < 0 ? figure4_iterations(out.degree) : settings.iterations;
  out.frame = make_frame(camera.width, camera.height);
  return out;
}

SurfaceRays surface_rays(const SurfaceView& s, const CameraFrame& cam) {
  SurfaceRays rays{};
  rays.camera = cam;
  rays.bounds = screen_bounds(s, cam);
  for (int a = 0; a < 3; ++a) rays.eye_box[a] = float((cam.eye[a] - double(s.centre[a])) * double(s.inv_half[a]));
  return rays;
}

SurfaceFrame CpuSurfaceRenderer::render(const AlgebraicSurface& surface, const Camera& camera,
                                        const SurfaceSettings& settings) {
  const SurfaceView& s = surface.view();
  SurfaceFrame out = begin_surface_frame(s, camera, settings);
  const bool frustum = settings.method == SurfaceMethod::kFrustum;
  cpu::SurfaceTileFn fn = nullptr;
  const RootFinder f = settings.root_finder;
  if (frustum) fn = cpu::select_frustum_tile(s.degree, f);
  else if (out.composition == SurfaceComposition::kTensor) fn = cpu::select_tensor_tile(s.tensor_degree, f);
  else fn = cpu::select_homogeneous_tile(s.degree, s.tensor_degree, f);

  const int tiles_x = (camera.width + cpu::kSurfaceTile - 1) / cpu::kSurfaceTile;
  const int tiles = tiles_x * ((camera.height + cpu::kSurfaceTile - 1) / cpu::kSurfaceTile);
  std::vector<cpu::TileCounts> counts(tiles);

  // Per-frame precomputation, part of the frame's time: the screen bounds (every method) and the
  // frustum form.
  const auto t0 = std::chrono::steady_clock::now();
  SurfaceRays rays = surface_rays(s, make_camera_frame(camera));
  std::optional<FrustumForm> form;
  if (frustum) {
    form.emplace(s, rays.camera, rays.bounds);
    rays.frustum = form->view();
  }
  Frame& frame = out.frame;
  const cpu::SurfaceTileJob job{&s, &rays, RootOptions<float>{out.iterations, settings.tolerance}, &settings.material,
                                &frame, tiles_x};
  const auto t1 = std::chrono::steady_clock::now();
  pool_->parallel_for(tiles, [&](int t) { counts[t] = fn(job, t); });
  const auto t2 = std::chrono::steady_clock::now();
  out.setup_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  frame.render_ms = std::chrono::duration<double, std::milli>(t2 - t0).count();
  frame.rays = std::int64_t(camera.width) * camera.height;
  for (const cpu::TileCounts& c : counts) {
    frame.hits += c.hits;
    out.box_rays += c.box_rays;
    out.root_iterations += c.iterations;
  }
  return out;
}

} // namespace waveiso
