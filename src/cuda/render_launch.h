// What the CUDA renderer's host code needs of the render kernels: their arguments and, per
// degree, the launcher of a configuration (defined in render_kernel.cuh, instantiated per
// degree in render_d{1,2,3}.cu so that the kernels compile in parallel).
#pragma once

#include <cuda_runtime.h>

#include <cstdint>

#include "../cpu/render.h"
#include "waveiso/accel/ray_cone.h"
#include "waveiso/render/pixel.h"
#include "waveiso/render/trace_lod.h"

namespace waveiso::cuda {

// Kernel arguments, passed by value (constant memory): the scene as seen on the device and
// where the frame goes. A single-resolution SceneView travels by value; a multiresolution
// frame's LodSceneView (eleven of them, 2.3 KB) by a pointer to its device copy, because the
// tracer indexes its levels at run time, and a by-value argument indexed at run time is first
// copied into every thread's local memory.
template <class Scene>
struct FrameJobOf {
  Scene scene; // SceneView (pointers into device memory), or a device pointer to a LodSceneView
  PixelRays rays;
  float iso;
  Material material;
  int width, height;
  float* depth;                // H×W
  float* normal;               // H×W×3
  uchar4* rgba;                // H×W
  std::uint8_t* level;         // H×W: the hit's wavelet level, kNoLevel on a miss
  unsigned long long* hits;    // incremented by each block's hit count
  BlockSpan* spans;            // per thread block (row-major over the grid), written by launch_cull
                               // and read by the render kernel; nullptr: every ray searches [0, inf)
};
using FrameJob = FrameJobOf<SceneView>;
using LodFrameJob = FrameJobOf<const LodSceneView*>;

// Launches the kernel of one configuration; returns the launch's error.
template <class Scene>
using LaunchFnOf = cudaError_t (*)(const FrameJobOf<Scene>& job, const RenderSettings& settings, dim3 grid,
                                   dim3 block, cudaStream_t stream);
using LaunchFn = LaunchFnOf<SceneView>;
using LodLaunchFn = LaunchFnOf<const LodSceneView*>;

// Screen-block culling (accel/ray_cone.h) of every thread block of `grid` (blocks of `block`
// pixels): job.spans[by · grid.x + bx] = block_span of block (bx, by), one thread per block,
// for the render kernel launched after it on the same stream. Instantiated for SceneView and
// const LodSceneView* (cull_kernel.cu).
template <class Scene>
cudaError_t launch_cull(const FrameJobOf<Scene>& job, dim3 grid, dim3 block, cudaStream_t stream);

// The launcher of (composition, root finder, method) for degree D: one of 21 kernels; nullptr
// for a composition this build has no kernels for.
template <int D>
LaunchFn select_launch(Composition c, RootFinder f, Method m);

// The same for multiresolution frames (render/trace_lod.h): SB2 with every root finder, and the
// sampling method (5 kernels per degree); nullptr for another composition.
template <int D>
LodLaunchFn select_lod_launch(Composition c, RootFinder f, Method m);

} // namespace waveiso::cuda
