// select_tile_fn<D>: the run-time choice of composition × root finder × method × scene kind
// (single- or multiresolution) × instruction set, dispatched once per frame into one of 42
// instantiations of the tile loop (render_kernel.h), or one whose block tracers are AVX2 twins
// (cpu_isa.h).
//
// Twins exist for the two methods of Table 3 only, the default exact method (SB2 with LR81) and
// sampling, single- and multiresolution: twins for all 42 loops would make the tri-cubic unit
// compile for far longer (one twinned exact loop adds about two minutes of its compile time on
// this project's 2-core machines). The other combinations run the baseline code, and every
// frame says which it ran (Frame::cpu_isa).
#pragma once

#include "../core/dispatch.h"
#include "cpu_isa.h"
#include "render_kernel.h"

namespace waveiso::cpu {

// The exact method's tile loop, in its AVX2 twin where isa asks for it and the method has one.
template <int D, bool Lod, Composition C, RootFinder F>
TileLoop exact_loop(CpuIsa isa) {
#ifdef WAVEISO_HAVE_AVX2_TWINS
  if constexpr (C == Composition::kSB2 && F == RootFinder::kLR81)
    if (isa == CpuIsa::kAvx2) return {&exact_tile<D, Lod, C, F, CpuIsa::kAvx2>, CpuIsa::kAvx2};
#endif
  (void)isa;
  return {&exact_tile<D, Lod, C, F, CpuIsa::kBaseline>, CpuIsa::kBaseline};
}

template <int D, bool Lod>
TileLoop sampling_loop(CpuIsa isa) {
#ifdef WAVEISO_HAVE_AVX2_TWINS
  if (isa == CpuIsa::kAvx2) return {&sampling_tile<D, Lod, CpuIsa::kAvx2>, CpuIsa::kAvx2};
#endif
  (void)isa;
  return {&sampling_tile<D, Lod, CpuIsa::kBaseline>, CpuIsa::kBaseline};
}

template <int D, bool Lod>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, CpuIsa isa) {
  if (m == Method::kSampling) return sampling_loop<D, Lod>(isa);
  return with_composition(c, [&](auto cc) {
    return with_root_finder(f, [&](auto ff) { return exact_loop<D, Lod, cc.value, ff.value>(isa); });
  });
}

template <int D>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, bool lod, CpuIsa isa) {
  return lod ? select_tile_fn<D, true>(c, f, m, isa) : select_tile_fn<D, false>(c, f, m, isa);
}

} // namespace waveiso::cpu
