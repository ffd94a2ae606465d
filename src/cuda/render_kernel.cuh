// The CUDA render kernel: one thread per pixel, a thread block per screen tile, the per-pixel
// code of render/pixel.h and render/trace.h (the CPU tiles run the same). Templated on the cell
// method, so that degree, composition and root finder are compile-time constants in the kernel,
// and dispatched once per frame on the host (select_launch<D>, instantiated per degree in
// render_d{1,2,3}.cu to keep builds parallel), as the CPU backend does.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "render_launch.h"
#include "waveiso/accel/ray_cone.h"
#include "waveiso/render/trace.h"
#include "waveiso/render/trace_lod.h"

#ifndef WAVEISO_CUDA_ALL_COMPOSITIONS
#error "WAVEISO_CUDA_ALL_COMPOSITIONS (0 or 1) must be defined by the build"
#endif

namespace waveiso::cuda {

__device__ inline const SceneView& scene_of(const SceneView& s) { return s; }
__device__ inline const LodSceneView& scene_of(const LodSceneView* s) { return *s; }

// One thread per thread block of the render grid (blocks of `tile` pixels): its BlockSpan.
template <class Scene>
__global__ void cull_blocks(FrameJobOf<Scene> job, dim3 grid, dim3 tile) {
  const unsigned b = blockIdx.x * blockDim.x + threadIdx.x;
  if (b >= grid.x * grid.y) return;
  const int r0 = int((b / grid.x) * tile.y), c0 = int((b % grid.x) * tile.x);
  const int r1 = min(r0 + int(tile.y), job.height), c1 = min(c0 + int(tile.x), job.width);
  job.spans[b] = block_span(octree_of(scene_of(job.scene)), job.rays.camera, job.rays.eye, job.rays.inv_spacing,
                            job.iso, r0, r1, c0, c1);
}

template <class Scene, class CellMethod>
__global__ void render_pixels(FrameJobOf<Scene> job, CellMethod method) {
  const int c = int(blockIdx.x * blockDim.x + threadIdx.x), r = int(blockIdx.y * blockDim.y + threadIdx.y);
  const bool inside = c < job.width && r < job.height;
  bool hit = false;
  if (inside) {
    BlockSpan span{0.0f, __builtin_huge_valf()};
    if (job.spans) span = job.spans[blockIdx.y * gridDim.x + blockIdx.x];
    const Vec3<double> dw = job.rays.world_direction(r, c);
    RayHit h{}; // a culled block's pixels: misses, untraced (as on the CPU)
    if (span.any())
      h = trace_first_hit(scene_of(job.scene), job.rays.eye, job.rays.cell_direction(dw), span.t_start, span.t_end,
                          job.iso, method);
    const PixelValue p = pixel_value(h, dw, job.rays.inv_spacing, job.material);
    const std::int64_t px = std::int64_t(r) * job.width + c;
    job.depth[px] = p.depth;
    job.normal[3 * px] = p.normal[0];
    job.normal[3 * px + 1] = p.normal[1];
    job.normal[3 * px + 2] = p.normal[2];
    job.rgba[px] = make_uchar4(p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]);
    job.level[px] = h.hit ? std::uint8_t(h.level) : kNoLevel;
    hit = h.hit;
  }
  const int block_hits = __syncthreads_count(hit); // every thread of the block reaches this
  if (threadIdx.x == 0 && threadIdx.y == 0 && block_hits > 0)
    atomicAdd(job.hits, static_cast<unsigned long long>(block_hits));
}

// A block of more threads than the kernel's registers allow (65536 per block: 1024 threads of
// up to 64 registers, 256 of the degree-3 kernels' 168-255) fails to launch with "too many
// resources requested"; say so in terms of the block the caller chose (CudaRenderer::set_block).
inline void require_block_fits(const void* kernel, dim3 block) {
  cudaFuncAttributes a{};
  if (cudaFuncGetAttributes(&a, kernel) != cudaSuccess) return; // the launch reports the error
  const int threads = int(block.x * block.y * block.z);
  if (threads > a.maxThreadsPerBlock)
    throw std::invalid_argument("thread block of " + std::to_string(block.x) + "x" + std::to_string(block.y) +
                                " pixels (" + std::to_string(threads) + " threads): this frame's kernel runs at most " +
                                std::to_string(a.maxThreadsPerBlock) + " threads per block (" +
                                std::to_string(a.numRegs) + " registers each); choose a smaller block");
}

template <int D, Composition C, RootFinder F, class Scene>
cudaError_t launch_exact(const FrameJobOf<Scene>& job, const RenderSettings& s, dim3 grid, dim3 block,
                         cudaStream_t stream) {
  require_block_fits(reinterpret_cast<const void*>(&render_pixels<Scene, ExactMethod<D, C, F>>), block);
  render_pixels<<<grid, block, 0, stream>>>(job, ExactMethod<D, C, F>{s.roots});
  return cudaGetLastError();
}

template <int D, class Scene>
cudaError_t launch_sampling(const FrameJobOf<Scene>& job, const RenderSettings& s, dim3 grid, dim3 block,
                            cudaStream_t stream) {
  const Vec3<double> inv = job.rays.inv_spacing;
  const SamplingMethod<D> m{sampling_step_t(s, {1.0 / inv.x, 1.0 / inv.y, 1.0 / inv.z}), s.sampling_bisections};
  require_block_fits(reinterpret_cast<const void*>(&render_pixels<Scene, SamplingMethod<D>>), block);
  render_pixels<<<grid, block, 0, stream>>>(job, m);
  return cudaGetLastError();
}

template <int D, Composition C, class Scene = SceneView>
LaunchFnOf<Scene> select_finder(RootFinder f) {
  switch (f) {
    case RootFinder::kLR81: return &launch_exact<D, C, RootFinder::kLR81, Scene>;
    case RootFinder::kMR07: return &launch_exact<D, C, RootFinder::kMR07, Scene>;
    case RootFinder::kRegulaFalsi: return &launch_exact<D, C, RootFinder::kRegulaFalsi, Scene>;
    case RootFinder::kSturm: return &launch_exact<D, C, RootFinder::kSturm, Scene>;
  }
  return nullptr;
}

// Every composition, or SB2 alone (WAVEISO_CUDA_ALL_COMPOSITIONS = 0: the Python extension's
// default build, a quarter of the kernels to compile; every root finder and sampling are kept).
// nullptr for a composition not compiled in.
template <int D>
LaunchFn select_launch(Composition c, RootFinder f, Method m) {
  if (m == Method::kSampling) return &launch_sampling<D, SceneView>;
  switch (c) {
#if WAVEISO_CUDA_ALL_COMPOSITIONS
    case Composition::kNaive: return select_finder<D, Composition::kNaive>(f);
    case Composition::kPF: return select_finder<D, Composition::kPF>(f);
    case Composition::kSB0: return select_finder<D, Composition::kSB0>(f);
    case Composition::kSB1: return select_finder<D, Composition::kSB1>(f);
#endif
    case Composition::kSB2: return select_finder<D, Composition::kSB2>(f);
    default: return nullptr;
  }
}

template <int D>
LodLaunchFn select_lod_launch(Composition c, RootFinder f, Method m) {
  if (m == Method::kSampling) return &launch_sampling<D, const LodSceneView*>;
  if (c != Composition::kSB2) return nullptr;
  return select_finder<D, Composition::kSB2, const LodSceneView*>(f);
}

// Explicit instantiation (EXTERN empty) or its declaration (EXTERN = extern) of Sturm's launcher
// of degree D and composition C for scenes of type SCENE.
#define WAVEISO_STURM_LAUNCHER(EXTERN, D, C, SCENE)                                               \
  EXTERN template cudaError_t launch_exact<D, Composition::C, RootFinder::kSturm, SCENE>(         \
      const FrameJobOf<SCENE>&, const RenderSettings&, dim3, dim3, cudaStream_t);

} // namespace waveiso::cuda
