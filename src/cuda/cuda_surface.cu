// CudaSurfaceRenderer: the surface and the frustum form's tables on the device, the launch of
// the configuration's kernel (surface_launch.h), the download of the frame.
#include <chrono>
#include <cstring>
#include <optional>
#include <string>

#include "../cpu/frustum_form.h"
#include "cuda_surface.h"
#include "device_frame.h"
#include "device_memory.h"
#include "host_timing.h"
#include "surface_launch.h"

#ifndef WAVEISO_CUDA_ALL_SURFACE_FINDERS
#error "WAVEISO_CUDA_ALL_SURFACE_FINDERS (0 or 1) must be defined by the build"
#endif

namespace waveiso {

using cuda::check;
using cuda::Clock;
using cuda::ms_since;

struct CudaSurfaceRenderer::Impl {
  // The surface last uploaded: its device copy, and the host copy it is compared with.
  cuda::DeviceMemory surface;
  std::optional<SurfaceView> uploaded;
  cuda::FrameBuffers frame;
  // The frustum form's tables, grown as needed.
  std::size_t table_floats = 0;
  cuda::DeviceMemory tables;
  cuda::DeviceMemory counts{3 * sizeof(unsigned long long)};
  cuda::Event start, stop;

  void reserve_tables(std::size_t floats) {
    if (floats <= table_floats) return;
    tables = cuda::DeviceMemory();
    table_floats = 0;
    tables = cuda::DeviceMemory(floats * sizeof(float));
    table_floats = floats;
  }
  // Byte-wise comparison: padding can only make equal views look different (an extra upload).
  void upload(const SurfaceView& s) {
    if (uploaded && std::memcmp(&*uploaded, &s, sizeof s) == 0) return;
    uploaded.reset();
    if (!surface.get()) surface = cuda::DeviceMemory(sizeof(SurfaceView));
    check(cudaMemcpy(surface.get(), &s, sizeof s, cudaMemcpyHostToDevice), "cudaMemcpy (surface upload)");
    uploaded = s;
  }
};

namespace {

// The settings' kernel, or BackendUnavailable when this build has none for its root finder.
template <RootFinder F>
cuda::SurfaceLaunchFn launcher(const SurfaceView& s, const SurfaceFrame& plan, bool frustum) {
  if (frustum) return cuda::frustum_launch<F>(s.degree);
  if (plan.composition == SurfaceComposition::kTensor) return cuda::tensor_launch<F>(s.tensor_degree);
  return cuda::homogeneous_launch<F>(s.degree, s.tensor_degree);
}

cuda::SurfaceLaunchFn pick(const SurfaceView& s, const SurfaceFrame& plan, const SurfaceSettings& settings) {
  const bool frustum = settings.method == SurfaceMethod::kFrustum;
  switch (settings.root_finder) {
    case RootFinder::kLR81: return launcher<RootFinder::kLR81>(s, plan, frustum);
#if WAVEISO_CUDA_ALL_SURFACE_FINDERS
    case RootFinder::kMR07: return launcher<RootFinder::kMR07>(s, plan, frustum);
    case RootFinder::kRegulaFalsi: return launcher<RootFinder::kRegulaFalsi>(s, plan, frustum);
    case RootFinder::kSturm: return launcher<RootFinder::kSturm>(s, plan, frustum);
#endif
    default:
      throw BackendUnavailable("this build's CUDA backend renders surfaces with the LR81 root finder only "
                               "(built with WAVEISO_CUDA_KERNELS=default; rebuild with =all for every one)");
  }
}

} // namespace

CudaSurfaceRenderer::CudaSurfaceRenderer() = default;
CudaSurfaceRenderer::~CudaSurfaceRenderer() = default;

SurfaceFrame CudaSurfaceRenderer::render(const AlgebraicSurface& surface, const Camera& camera,
                                         const SurfaceSettings& settings, CudaTimings* timings) {
  const SurfaceView& s = surface.view();
  check_surface_inputs(camera, settings); // before anything is allocated
  SurfaceFrame out = begin_surface_frame(s, camera, settings);
  cuda::require_device(); // after every check of the inputs, as the header says
  const cuda::SurfaceLaunchFn launch = pick(s, out, settings);
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& b = *impl_;
  const std::size_t pixels = std::size_t(camera.width) * camera.height;
  b.frame.reserve(pixels);

  // Per-frame precomputation, as on the CPU, and its uploads: part of the frame's time.
  const auto t0 = Clock::now();
  b.upload(s);
  cuda::SurfaceFrameJob job{};
  job.rays = surface_rays(s, make_camera_frame(camera));
  if (settings.method == SurfaceMethod::kFrustum) {
    const FrustumForm form(s, job.rays.camera, job.rays.bounds);
    const FrustumView v = form.view();
    const std::size_t n = std::size_t(v.degree) + 1, columns = std::size_t(v.cols) * n * n,
                      rows = std::size_t(v.rows) * n;
    b.reserve_tables(columns + rows);
    job.rays.frustum = v;
    job.rays.frustum.columns = job.rays.frustum.row_basis = nullptr; // no pixel reads them (cols = 0)
    if (columns + rows > 0) {
      float* device = b.tables.get<float>();
      check(cudaMemcpy(device, v.columns, columns * sizeof(float), cudaMemcpyHostToDevice),
            "cudaMemcpy (frustum form columns)");
      check(cudaMemcpy(device + columns, v.row_basis, rows * sizeof(float), cudaMemcpyHostToDevice),
            "cudaMemcpy (frustum form rows)");
      job.rays.frustum.columns = device;
      job.rays.frustum.row_basis = device + columns;
    }
  }
  out.setup_ms = ms_since(t0);

  job.surface = b.surface.get<SurfaceView>();
  job.material = settings.material;
  job.width = camera.width;
  job.height = camera.height;
  b.frame.bind_outputs(job);
  job.counts = b.counts.get<unsigned long long>();
  const dim3 block{unsigned(kBlockX), unsigned(kBlockY)};
  const dim3 grid{(unsigned(camera.width) + block.x - 1) / block.x, (unsigned(camera.height) + block.y - 1) / block.y};

  check(cudaMemsetAsync(job.counts, 0, 3 * sizeof(unsigned long long)), "cudaMemsetAsync");
  check(cudaEventRecord(b.start.get()), "cudaEventRecord");
  check(launch(job, RootOptions<float>{out.iterations, settings.tolerance}, grid, block, nullptr),
        "surface kernel launch");
  check(cudaEventRecord(b.stop.get()), "cudaEventRecord");
  check(cudaEventSynchronize(b.stop.get()), "surface kernel");
  const auto t1 = Clock::now();
  Frame& frame = out.frame;
  unsigned long long counts[3] = {0, 0, 0};
  b.frame.download(frame);
  check(cudaMemcpy(counts, job.counts, sizeof counts, cudaMemcpyDeviceToHost), "cudaMemcpy (counts)");
  frame.render_ms = ms_since(t0);
  float kernel_ms = 0;
  check(cudaEventElapsedTime(&kernel_ms, b.start.get(), b.stop.get()), "cudaEventElapsedTime");
  if (timings) {
    timings->kernel_ms = kernel_ms;
    timings->download_ms = ms_since(t1);
  }
  frame.rays = std::int64_t(pixels);
  frame.hits = std::int64_t(counts[0]);
  out.box_rays = std::int64_t(counts[1]);
  out.root_iterations = std::int64_t(counts[2]);
  return out;
}

} // namespace waveiso
