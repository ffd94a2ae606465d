// The tile loops of degree 2 (one translation unit per degree keeps builds parallel).
#include "render_select.h"

namespace waveiso::cpu {
template TileLoop select_tile_fn<2>(Composition, RootFinder, Method, bool, CpuIsa);
} // namespace waveiso::cpu
