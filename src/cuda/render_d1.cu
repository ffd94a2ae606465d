// The render kernels of degree 1 (one translation unit per degree keeps builds parallel).
#include "render_kernel.cuh"

namespace waveiso::cuda {
template LaunchFn select_launch<1>(Composition, RootFinder, Method);
template LodLaunchFn select_lod_launch<1>(Composition, RootFinder, Method);
} // namespace waveiso::cuda
