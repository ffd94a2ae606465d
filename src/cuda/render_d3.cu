// The render kernels of degree 3 (one translation unit per degree keeps builds parallel), but
// for Sturm's, which render_d3_sturm.cu compiles apart.
#include "render_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_STURM_LAUNCHER(extern, 3, kSB2, SceneView)
WAVEISO_STURM_LAUNCHER(extern, 3, kSB2, const LodSceneView*)
#if WAVEISO_CUDA_ALL_COMPOSITIONS
WAVEISO_STURM_LAUNCHER(extern, 3, kNaive, SceneView)
WAVEISO_STURM_LAUNCHER(extern, 3, kPF, SceneView)
WAVEISO_STURM_LAUNCHER(extern, 3, kSB0, SceneView)
WAVEISO_STURM_LAUNCHER(extern, 3, kSB1, SceneView)
#endif
template LaunchFn select_launch<3>(Composition, RootFinder, Method);
template LodLaunchFn select_lod_launch<3>(Composition, RootFinder, Method);
} // namespace waveiso::cuda
