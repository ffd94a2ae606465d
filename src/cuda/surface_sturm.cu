// The surface kernels of one root finder, Sturm: every method, composition and degree. They spill
// from degree 10 on; src/cuda/CMakeLists.txt builds this file with spills as warnings.
#include "surface_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_SURFACE_LAUNCHERS(kSturm)
} // namespace waveiso::cuda
