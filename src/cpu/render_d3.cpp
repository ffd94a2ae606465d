// The tile loops of degree 3 (one translation unit per degree keeps builds parallel).
#include "render_select.h"

namespace waveiso::cpu {
template TileLoop select_tile_fn<3>(Composition, RootFinder, Method, bool, CpuIsa);
} // namespace waveiso::cpu
