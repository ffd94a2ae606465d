// Sturm's render kernels of degree 3, apart from the others because they are the only ones that
// spill: the Sturm sequence of a degree-9 polynomial is 55 coefficients in double, run-time
// indexed (so in local memory by design, as the paper's Table 2 notes), and the registers left
// beside the traversal and the composition do not hold the rest. src/cuda/CMakeLists.txt builds
// this file with spills reported as warnings instead of errors; bench/cuda/render_resources.py
// reports how much.
#include "render_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_STURM_LAUNCHER(, 3, kSB2, SceneView)
WAVEISO_STURM_LAUNCHER(, 3, kSB2, const LodSceneView*)
#if WAVEISO_CUDA_ALL_COMPOSITIONS
WAVEISO_STURM_LAUNCHER(, 3, kNaive, SceneView)
WAVEISO_STURM_LAUNCHER(, 3, kPF, SceneView)
WAVEISO_STURM_LAUNCHER(, 3, kSB0, SceneView)
WAVEISO_STURM_LAUNCHER(, 3, kSB1, SceneView)
#endif
} // namespace waveiso::cuda
