// The surface kernels of one root finder, regula falsi: every method, composition and degree.
#include "surface_kernel.cuh"

namespace waveiso::cuda {
WAVEISO_SURFACE_LAUNCHERS(kRegulaFalsi)
} // namespace waveiso::cuda
