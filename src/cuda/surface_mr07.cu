// The surface kernels of one root finder, MR07: every method, composition and degree.
#include "surface_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_SURFACE_LAUNCHERS(kMR07)
} // namespace waveiso::cuda
