// What the CUDA renderer's host code needs of the render kernels: their arguments and, per
// degree, the launcher of a configuration (defined in render_kernel.cuh, instantiated per
// degree in render_d{1,2,3}.cu so that the kernels compile in parallel).
#pragma once

#include <cuda_runtime.h>

#include <cstdint>

#include "../cpu/render.h"
#include "waveiso/render/pixel.h"
#include "waveiso/render/trace_lod.h"

namespace waveiso::cuda {

// Kernel arguments, passed by value (constant memory): the scene as seen on the device (one
// level, or the levels of a multiresolution frame) and where the frame goes.
template <class Scene>
struct FrameJobOf {
  Scene scene; // pointers into device memory
  PixelRays rays;
  float iso;
  Material material;
  int width, height;
  float* depth;                // H×W
  float* normal;               // H×W×3
  uchar4* rgba;                // H×W
  std::uint8_t* level;         // H×W: the hit's wavelet level, kNoLevel on a miss
  unsigned long long* hits;    // incremented by each block's hit count
};
using FrameJob = FrameJobOf<SceneView>;
using LodFrameJob = FrameJobOf<LodSceneView>;
// Kernel parameters are limited to 4 KB (before CUDA 12.1 and Volta); the eleven levels of a
// LodSceneView take about 2.3 KB of it.
static_assert(sizeof(LodFrameJob) <= 4096, "multiresolution kernel arguments exceed 4 KB");

// Launches the kernel of one configuration; returns the launch's error.
template <class Scene>
using LaunchFnOf = cudaError_t (*)(const FrameJobOf<Scene>& job, const RenderSettings& settings, dim3 grid,
                                   dim3 block, cudaStream_t stream);
using LaunchFn = LaunchFnOf<SceneView>;
using LodLaunchFn = LaunchFnOf<LodSceneView>;

// The launcher of (composition, root finder, method) for degree D: one of 21 kernels; nullptr
// for a composition this build has no kernels for.
template <int D>
LaunchFn select_launch(Composition c, RootFinder f, Method m);

// The same for multiresolution frames (render/trace_lod.h): SB2 with every root finder, and the
// sampling method (5 kernels per degree); nullptr for another composition.
template <int D>
LodLaunchFn select_lod_launch(Composition c, RootFinder f, Method m);

} // namespace waveiso::cuda
