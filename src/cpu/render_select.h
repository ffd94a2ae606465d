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

template <int D, bool Lod, Composition C>
TileLoop select_finder(RootFinder f, CpuIsa isa) {
  switch (f) {
    case RootFinder::kLR81: return exact_loop<D, Lod, C, RootFinder::kLR81>(isa);
    case RootFinder::kMR07: return exact_loop<D, Lod, C, RootFinder::kMR07>(isa);
    case RootFinder::kRegulaFalsi: return exact_loop<D, Lod, C, RootFinder::kRegulaFalsi>(isa);
    case RootFinder::kSturm: return exact_loop<D, Lod, C, RootFinder::kSturm>(isa);
  }
  return {};
}

template <int D, bool Lod>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, CpuIsa isa) {
  if (m == Method::kSampling) return sampling_loop<D, Lod>(isa);
  switch (c) {
    case Composition::kNaive: return select_finder<D, Lod, Composition::kNaive>(f, isa);
    case Composition::kPF: return select_finder<D, Lod, Composition::kPF>(f, isa);
    case Composition::kSB0: return select_finder<D, Lod, Composition::kSB0>(f, isa);
    case Composition::kSB1: return select_finder<D, Lod, Composition::kSB1>(f, isa);
    case Composition::kSB2: return select_finder<D, Lod, Composition::kSB2>(f, isa);
  }
  return {};
}

template <int D>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, bool lod, CpuIsa isa) {
  return lod ? select_tile_fn<D, true>(c, f, m, isa) : select_tile_fn<D, false>(c, f, m, isa);
}

} // namespace waveiso::cpu
