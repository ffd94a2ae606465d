// CudaScene (the scene blob on the device) and CudaRenderer (frame buffers, launch, download).
#include <cstring>
#include <string>

#include "../core/dispatch.h"
#include "cuda_backend.h"
#include "cuda_lod.h"
#include "device_frame.h"
#include "device_memory.h"
#include "device_scene.h"
#include "host_timing.h"
#include "render_launch.h"

namespace waveiso {

using cuda::check;
using cuda::Clock;
using cuda::ms_since;
using cuda::require_device;

// ---- the scene on the device ----------------------------------------------------------------

CudaScene::CudaScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CudaScene::CudaScene(CudaScene&&) noexcept = default;
CudaScene& CudaScene::operator=(CudaScene&&) noexcept = default;
CudaScene::~CudaScene() = default;
int CudaScene::degree() const { return impl_->layout.degree; }
std::size_t CudaScene::bytes() const { return impl_->layout.bytes; }
double CudaScene::pack_ms() const { return impl_->pack_ms; }
double CudaScene::upload_ms() const { return impl_->upload_ms; }

CudaScene CudaRenderer::upload(const Volume& volume, const Octree& tree) {
  auto impl = std::make_unique<CudaScene::Impl>();
  impl->layout = scene_blob_layout(volume, tree); // checks that the octree covers the volume
  require_device();
  impl->origin = volume.origin();
  impl->spacing = volume.spacing();
  // Packed into page-locked memory so that the copy runs at the bus's speed, in one transfer
  // (pack_ms: the packing alone, not the allocation).
  cuda::PinnedMemory staging(impl->layout.bytes);
  auto t0 = Clock::now();
  pack_scene_blob(volume, tree, impl->layout, staging.get<std::byte>());
  impl->pack_ms = ms_since(t0);
  impl->blob = cuda::DeviceMemory(impl->layout.bytes);
  t0 = Clock::now();
  check(cudaMemcpy(impl->blob.get(), staging.get(), impl->layout.bytes, cudaMemcpyHostToDevice),
        "cudaMemcpy (scene upload)");
  impl->upload_ms = ms_since(t0);
  impl->view = scene_view_at(impl->layout, impl->blob.get());
  return CudaScene(std::move(impl));
}

// ---- frames ---------------------------------------------------------------------------------

struct CudaRenderer::Buffers {
  cuda::FrameBuffers frame;
  cuda::DeviceMemory hits;
  cuda::DeviceMemory spans; // per thread block: the cull kernel's BlockSpan
  cuda::Event start, stop;
};

CudaRenderer::CudaRenderer() = default;
CudaRenderer::~CudaRenderer() = default;

Frame CudaRenderer::render(const Volume& volume, const Octree& tree, const Camera& camera, float iso,
                           const RenderSettings& settings, CudaTimings* timings) {
  check_render_inputs(camera, iso, settings, tree.degree()); // before any upload
  return render(upload(volume, tree), camera, iso, settings, timings);
}

namespace {
// The degree's launcher, or BackendUnavailable when this build has no kernel for the settings.
template <class Scene, class Select>
cuda::LaunchFnOf<Scene> pick(int degree, const RenderSettings& s, Select&& select, const char* missing) {
  cuda::LaunchFnOf<Scene> launch = select(degree, s);
  if (!launch) throw BackendUnavailable(missing);
  return launch;
}

// One frame of `scene` (device pointers) with `launch`: the kernel, its time, the download.
template <class Scene>
Frame run_frame(std::unique_ptr<CudaRenderer::Buffers>& buffers, dim3 block, const Scene& scene, int degree,
                Vec3<double> origin, Vec3<double> spacing, cuda::LaunchFnOf<Scene> launch, const Camera& camera,
                float iso, const RenderSettings& settings, CudaTimings* timings) {
  if (!buffers) {
    buffers = std::make_unique<CudaRenderer::Buffers>();
    buffers->hits = cuda::DeviceMemory(sizeof(unsigned long long));
  }
  CudaRenderer::Buffers& b = *buffers;
  const std::size_t pixels = std::size_t(camera.width) * camera.height;
  b.frame.reserve(pixels);
  Frame frame = make_frame(camera.width, camera.height);

  const Vec3<double> inv{1.0 / spacing.x, 1.0 / spacing.y, 1.0 / spacing.z};
  const CameraFrame cam = make_camera_frame(camera);
  cuda::FrameJobOf<Scene> job{};
  job.scene = scene;
  job.rays = with_degree(degree, [&](auto d) { return make_pixel_rays<d.value>(cam, origin, inv); });
  job.iso = iso;
  job.material = settings.material;
  job.width = camera.width;
  job.height = camera.height;
  b.frame.bind_outputs(job);
  job.hits = b.hits.get<unsigned long long>();
  const dim3 grid{(unsigned(camera.width) + block.x - 1) / block.x, (unsigned(camera.height) + block.y - 1) / block.y};
  // Screen-block culling (accel/ray_cone.h) per thread block, whatever cull_block's size: a
  // block's threads share one cone walk, in a kernel of its own so that the render kernel's
  // registers and stack stay those of one ray.
  if (settings.cull_block > 0) {
    const std::size_t bytes = std::size_t(grid.x) * grid.y * sizeof(BlockSpan);
    if (b.spans.bytes() < bytes) b.spans = cuda::DeviceMemory(bytes);
    job.spans = b.spans.get<BlockSpan>();
  }

  const auto t0 = Clock::now();
  check(cudaMemsetAsync(job.hits, 0, sizeof(unsigned long long)), "cudaMemsetAsync");
  check(cudaEventRecord(b.start.get()), "cudaEventRecord");
  if (job.spans) check(cuda::launch_cull(job, grid, block, nullptr), "cull kernel launch");
  check(launch(job, settings, grid, block, nullptr), "render kernel launch");
  check(cudaEventRecord(b.stop.get()), "cudaEventRecord");
  check(cudaEventSynchronize(b.stop.get()), "render kernel");
  const auto t1 = Clock::now();
  unsigned long long hits = 0;
  b.frame.download(frame);
  check(cudaMemcpy(&hits, job.hits, sizeof hits, cudaMemcpyDeviceToHost), "cudaMemcpy (hits)");
  frame.render_ms = ms_since(t0);
  float kernel_ms = 0;
  check(cudaEventElapsedTime(&kernel_ms, b.start.get(), b.stop.get()), "cudaEventElapsedTime");
  if (timings) {
    timings->kernel_ms = kernel_ms;
    timings->download_ms = ms_since(t1);
  }
  frame.rays = std::int64_t(pixels);
  frame.hits = std::int64_t(hits);
  return frame;
}
} // namespace

Frame CudaRenderer::render(const CudaScene& scene, const Camera& camera, float iso,
                           const RenderSettings& settings, CudaTimings* timings) {
  const CudaScene::Impl& s = scene.impl();
  check_render_inputs(camera, iso, settings, s.layout.degree);
  check_sampling_grid(settings, camera, s.origin, s.spacing, s.layout.n);
  require_device();
  const cuda::LaunchFn launch = pick<SceneView>(
      s.layout.degree, settings,
      [](int scene_degree, const RenderSettings& rs) {
        return with_degree(scene_degree, [&](auto d) {
          return cuda::select_launch<d.value>(rs.composition, rs.root_finder, rs.method);
        });
      },
      "this build's CUDA backend has kernels for the SB2 composition only "
      "(built with WAVEISO_CUDA_KERNELS=default; rebuild with =all for every one)");
  return run_frame(buffers_, dim3(unsigned(block_x_), unsigned(block_y_)), s.view, s.layout.degree, s.origin,
                   s.spacing, launch, camera, iso, settings, timings);
}

Frame CudaRenderer::render(const LodReconstruction& lod, CudaChunkReconstructor& device, const Camera& camera,
                           float iso, const RenderSettings& settings, CudaTimings* timings) {
  const int degree = lod.hierarchy().degree();
  check_render_inputs(camera, iso, settings, degree);
  check_sampling_grid(settings, camera, lod.volume().origin(), lod.volume().spacing(), lod.volume().grid().n);
  require_device();
  if (lod.device() != &device)
    throw std::invalid_argument("CUDA multiresolution frame: the reconstruction's last update did not run on "
                                "this device reconstructor");
  const cuda::LodLaunchFn launch = pick<const LodSceneView*>(
      degree, settings,
      [](int scene_degree, const RenderSettings& rs) {
        return with_degree(scene_degree, [&](auto d) {
          return cuda::select_lod_launch<d.value>(rs.composition, rs.root_finder, rs.method);
        });
      },
      "the CUDA backend renders multiresolution frames with the SB2 composition only (or the "
      "sampling method)");
  const LodSceneView* view = device.upload_view(lod);
  return run_frame(buffers_, dim3(unsigned(block_x_), unsigned(block_y_)), view, degree, lod.volume().origin(),
                   lod.volume().spacing(), launch, camera, iso, settings, timings);
}

} // namespace waveiso
