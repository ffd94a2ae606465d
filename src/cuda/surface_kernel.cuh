// The CUDA surface kernel: one thread per pixel, a thread block per screen tile, each thread
// the per-pixel code that the CPU tiles run (waveiso/algebraic/surface_pixel.h). Templated on
// the method, so that method, composition, degree and root finder are compile-time constants in
// the kernel, and dispatched once per frame on the host (as the CPU backend does).
#pragma once

#include <array>
#include <utility>

#include "surface_launch.h"

namespace waveiso::cuda {

// Precondition: blockDim.x · blockDim.y is a multiple of 32 (whole warps).
template <class Method>
__global__ void surface_pixels(SurfaceFrameJob job, Method method) {
  const int c = int(blockIdx.x * blockDim.x + threadIdx.x), r = int(blockIdx.y * blockDim.y + threadIdx.y);
  SurfacePixel p{};
  if (c < job.width && r < job.height) {
    p = surface_pixel(method, *job.surface, job.rays, job.material, r, c);
    const std::int64_t px = std::int64_t(r) * job.width + c;
    job.depth[px] = p.value.depth;
    job.normal[3 * px] = p.value.normal[0];
    job.normal[3 * px + 1] = p.value.normal[1];
    job.normal[3 * px + 2] = p.value.normal[2];
    job.rgba[px] = make_uchar4(p.value.rgba[0], p.value.rgba[1], p.value.rgba[2], p.value.rgba[3]);
    job.level[px] = p.hit ? 0 : kNoLevel;
  }
  // Every thread of the warp reaches this (threads outside the image count nothing).
  const unsigned hits = __popc(__ballot_sync(0xffffffffu, p.hit));
  const unsigned box_rays = __popc(__ballot_sync(0xffffffffu, p.in_box));
  const unsigned iterations = __reduce_add_sync(0xffffffffu, unsigned(p.iterations));
  if ((threadIdx.y * blockDim.x + threadIdx.x) % 32 == 0) {
    if (hits) atomicAdd(&job.counts[0], static_cast<unsigned long long>(hits));
    if (box_rays) atomicAdd(&job.counts[1], static_cast<unsigned long long>(box_rays));
    if (iterations) atomicAdd(&job.counts[2], static_cast<unsigned long long>(iterations));
  }
}

template <class Method>
cudaError_t launch_surface(const SurfaceFrameJob& job, const RootOptions<float>& roots, dim3 grid, dim3 block,
                           cudaStream_t stream) {
  surface_pixels<<<grid, block, 0, stream>>>(job, Method{roots});
  return cudaGetLastError();
}

// Kernel families: K::Method<n, F> for the degree parameter n each is dispatched on.
struct HomogeneousDynamicKernels { // n = d, the total degree; compose_homogeneous_dynamic
  template <int N, RootFinder F>
  using Method = SurfaceExactMethod<SurfaceComposition::kHomogeneous, N, 0, F>;
};
struct TensorKernels { // n = D, the tensor degree
  template <int D, RootFinder F>
  using Method = SurfaceExactMethod<SurfaceComposition::kTensor, 3 * D, D, F>;
};
struct FrustumKernels { // n = d
  template <int N, RootFinder F>
  using Method = SurfaceFrustumMethod<N, F>;
};

// The launcher of finder F and degree parameter n in [First, First + sizeof...(Is)).
template <class K, RootFinder F, int First, int... Is>
SurfaceLaunchFn select_launch(int n, std::integer_sequence<int, Is...>) {
  static constexpr std::array<SurfaceLaunchFn, sizeof...(Is)> table{
      &launch_surface<typename K::template Method<First + Is, F>>...};
  return table[n - First];
}

// The tables of surface_launch.h for one root finder, instantiated by surface_<finder>.cu.
template <RootFinder F>
SurfaceLaunchFn homogeneous_launch(int degree, int tensor_degree) {
  using H = SurfaceComposition;
  if (degree == 3 * tensor_degree) switch (tensor_degree) { // the Figure 4 surfaces: unrolled
      case 1: return &launch_surface<SurfaceExactMethod<H::kHomogeneous, 3, 1, F>>;
      case 2: return &launch_surface<SurfaceExactMethod<H::kHomogeneous, 6, 2, F>>;
      case 3: return &launch_surface<SurfaceExactMethod<H::kHomogeneous, 9, 3, F>>;
      default: break;
    }
  return select_launch<HomogeneousDynamicKernels, F, 1>(degree, std::make_integer_sequence<int, kMaxSurfaceDegree>{});
}

template <RootFinder F>
SurfaceLaunchFn tensor_launch(int tensor_degree) {
  return select_launch<TensorKernels, F, 1>(tensor_degree, std::make_integer_sequence<int, kMaxAxisDegree>{});
}

template <RootFinder F>
SurfaceLaunchFn frustum_launch(int degree) {
  return select_launch<FrustumKernels, F, 1>(degree, std::make_integer_sequence<int, kMaxSurfaceDegree>{});
}

#define WAVEISO_SURFACE_LAUNCHERS(F)                                          \
  template SurfaceLaunchFn homogeneous_launch<RootFinder::F>(int, int);       \
  template SurfaceLaunchFn tensor_launch<RootFinder::F>(int);                 \
  template SurfaceLaunchFn frustum_launch<RootFinder::F>(int);

} // namespace waveiso::cuda
