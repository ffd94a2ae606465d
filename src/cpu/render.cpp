#include "render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "../core/dispatch.h"
#include "render_kernel.h"

namespace waveiso {

CpuRenderer::CpuRenderer(int threads) : pool_(std::make_unique<ThreadPool>(threads)) {}

Frame make_frame(int width, int height) {
  Frame frame;
  frame.width = width;
  frame.height = height;
  const std::size_t pixels = std::size_t(width) * height;
  frame.depth.resize(pixels);
  frame.normal.resize(3 * pixels);
  frame.rgba.resize(4 * pixels);
  frame.level.resize(pixels);
  return frame;
}

void check_camera(const Camera& camera) {
  if (const char* problem = camera_problem(camera)) throw std::invalid_argument(problem);
  if (camera.width > kMaxImageSide || camera.height > kMaxImageSide)
    throw std::invalid_argument("image size " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " exceeds " +
                                std::to_string(kMaxImageSide) + " pixels per side");
}

void check_render_inputs(const Camera& camera, float iso, const RenderSettings& settings, int degree) {
  check_camera(camera);
  if (!std::isfinite(iso)) throw std::invalid_argument("isovalue is not finite");
  if (!(settings.sampling_step > 0.0f) || !std::isfinite(settings.sampling_step))
    throw std::invalid_argument("sampling step must be finite and > 0");
  const int block = settings.cull_block;
  if (block < 0 || block > cpu::kTile || (block > 0 && cpu::kTile % block != 0))
    throw std::invalid_argument("cull block of " + std::to_string(block) + " pixels: expected 0 (off) or a divisor of " +
                                std::to_string(cpu::kTile));
  if (degree < 1 || degree > 3) throw std::invalid_argument("octree degree must be 1, 2 or 3");
}

float sampling_step_t(const RenderSettings& settings, Vec3<double> spacing) {
  // step in voxels -> step in t: |d| in index space is the number of voxels per unit of t
  // (direction-dependent for anisotropic spacing); use the smallest spacing as the voxel.
  const double smallest = std::min({spacing.x, spacing.y, spacing.z});
  return float(settings.sampling_step * smallest);
}

void check_sampling_grid(const RenderSettings& settings, const Camera& camera, Vec3<double> origin,
                         Vec3<double> spacing, const int (&n)[3]) {
  if (settings.method != Method::kSampling) return;
  const float h = sampling_step_t(settings, spacing);
  char text[200];
  if (!std::isnormal(h)) {
    std::snprintf(text, sizeof text, "sampling step of %g voxels is %g in world units, not a normal float: rescale "
                  "the spacing", double(settings.sampling_step), double(h));
    throw std::invalid_argument(text);
  }
  double farthest = 0.0; // the box corner farthest from the eye
  for (int corner = 0; corner < 8; ++corner) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double p = origin[a] + ((corner >> a) & 1 ? (n[a] - 1) * spacing[a] : 0.0) - camera.eye[a];
      d2 += p * p;
    }
    farthest = std::max(farthest, std::sqrt(d2));
  }
  if (!(farthest / h < 0x1p62)) {
    std::snprintf(text, sizeof text, "sampling: the volume reaches %g steps from the eye, beyond the 2^62 its sample "
                  "counter indexes: move the eye closer", farthest / h);
    throw std::invalid_argument(text);
  }
}

Frame CpuRenderer::render(const Volume& volume, const Octree& tree, const Camera& camera, float iso,
                          const RenderSettings& settings) {
  tree.check_fits(volume.grid().n);
  SceneView scene;
  scene.grid = volume.grid();
  scene.tree = tree.view();
  const int degree = tree.degree();
  for (int a = 0; a < 3; ++a) scene.cells[a] = cell_count(degree, volume.size(a));
  return render_scene(&scene, nullptr, volume, degree, camera, iso, settings);
}

Frame CpuRenderer::render(const LodReconstruction& lod, const Camera& camera, float iso,
                          const RenderSettings& settings) {
  const LodSceneView view = lod.view();
  return render_scene(nullptr, &view, lod.volume(), lod.hierarchy().degree(), camera, iso, settings);
}

Frame CpuRenderer::render_scene(const SceneView* scene, const LodSceneView* lod,
                                const Volume& volume, int degree, const Camera& camera, float iso,
                                const RenderSettings& settings) {
  check_render_inputs(camera, iso, settings, degree);
  check_sampling_grid(settings, camera, volume.origin(), volume.spacing(), volume.grid().n);
  const bool multi = lod != nullptr;
  const cpu::CpuIsa isa = settings.avx2 ? cpu::best_cpu_isa() : cpu::CpuIsa::kBaseline;
  const RenderSettings& s = settings;
  const cpu::TileLoop loop = with_degree(degree, [&](auto d) {
    return cpu::select_tile_fn<d.value>(s.composition, s.root_finder, s.method, multi, isa);
  });
  const cpu::TileFn fn = loop.fn;

  const CameraFrame cam = make_camera_frame(camera);
  Frame frame = make_frame(camera.width, camera.height);
  cpu::TileJob job{scene, lod, &cam, volume.origin(),
                   {1.0 / volume.spacing().x, 1.0 / volume.spacing().y, 1.0 / volume.spacing().z},
                   iso, &settings, &frame, (camera.width + cpu::kTile - 1) / cpu::kTile};
  const int tiles = job.tiles_x * ((camera.height + cpu::kTile - 1) / cpu::kTile);
  std::vector<std::int64_t> hits(tiles, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pool_->parallel_for(tiles, [&](int t) { hits[t] = fn(job, t); });
  const auto t1 = std::chrono::steady_clock::now();
  frame.render_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  frame.rays = std::int64_t(camera.width) * camera.height;
  for (auto h : hits) frame.hits += h;
  frame.cpu_isa = cpu::isa_name(loop.isa);
  return frame;
}

} // namespace waveiso
