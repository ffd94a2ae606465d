// The surface kernels of one root finder, LR81: every method, composition and degree.
#include "surface_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_SURFACE_LAUNCHERS(kLR81)
} // namespace waveiso::cuda
