// The screen-block cull kernel (render_kernel.cuh: cull_blocks) and its launcher, for single- and
// multiresolution scenes: config-independent, so compiled once, apart from the render kernels.
#include "render_kernel.cuh"

namespace waveiso::cuda {

template <class Scene>
cudaError_t launch_cull(const FrameJobOf<Scene>& job, dim3 grid, dim3 block, cudaStream_t stream) {
  constexpr unsigned kThreads = 128;
  const unsigned blocks = grid.x * grid.y;
  cull_blocks<<<(blocks + kThreads - 1) / kThreads, kThreads, 0, stream>>>(job, grid, block);
  return cudaGetLastError();
}

template cudaError_t launch_cull<SceneView>(const FrameJob&, dim3, dim3, cudaStream_t);
template cudaError_t launch_cull<const LodSceneView*>(const LodFrameJob&, dim3, dim3, cudaStream_t);

} // namespace waveiso::cuda
