// What the CUDA surface renderer's host code needs of its kernels: their arguments and the
// launcher of a configuration (the kernel in surface_kernel.cuh, its tables instantiated in
// surface_{homogeneous,tensor,frustum}.cu so that they compile in parallel).
#pragma once

#include <cuda_runtime.h>

#include <cstdint>

#include "../cpu/render.h" // kNoLevel
#include "waveiso/algebraic/surface_pixel.h"

namespace waveiso::cuda {

// Kernel arguments, passed by value: the surface by a pointer to its device copy (the
// compositions index its coefficient table at run time, and a by-value argument indexed at run
// time would first be copied into every thread's local memory), the frame's rays (the frustum
// form's tables in device memory) and where the frame goes.
struct SurfaceFrameJob {
  const SurfaceView* surface;
  SurfaceRays rays;
  Material material;
  int width, height;
  float* depth;                 // H×W
  float* normal;                // H×W×3
  uchar4* rgba;                 // H×W
  std::uint8_t* level;          // H×W: 0 on a hit, kNoLevel on a miss
  unsigned long long* counts;   // [hits, rays that meet the box, root iterations], added per warp
};

// Launches the kernel of one configuration; returns the launch's error.
using SurfaceLaunchFn = cudaError_t (*)(const SurfaceFrameJob& job, const RootOptions<float>& roots, dim3 grid,
                                        dim3 block, cudaStream_t stream);

// The launchers of root finder F (defined in surface_kernel.cuh, instantiated per finder in
// surface_{lr81,mr07,rf,sturm}.cu: one translation unit each keeps builds parallel).
//   homogeneous_launch  our method, composition kHomogeneous, total degree 1..kMaxSurfaceDegree:
//                       unrolled where the total degree is 3D for a tensor degree D <=
//                       kMaxUnrolledDegree (the Figure 4 surfaces), with run-time loop bounds
//                       (compose_homogeneous_dynamic) elsewhere.
//   tensor_launch       our method, composition kTensor, tensor degree 1..kMaxAxisDegree.
//   frustum_launch      the frustum form, degree 1..kMaxSurfaceDegree.
template <RootFinder F>
SurfaceLaunchFn homogeneous_launch(int degree, int tensor_degree);
template <RootFinder F>
SurfaceLaunchFn tensor_launch(int tensor_degree);
template <RootFinder F>
SurfaceLaunchFn frustum_launch(int degree);

} // namespace waveiso::cuda
