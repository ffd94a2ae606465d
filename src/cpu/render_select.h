// select_tile_fn<D>: the run-time choice of composition × root finder × method × scene kind
// (single- or multiresolution) × instruction set, dispatched once per frame into one of 42
// instantiations of the tile loop (render_kernel.h) or an AVX2 twin (cpu_isa.h).
//
// Twins exist for the two methods of Table 3 only, the default exact method (SB2 with LR81) and
// sampling, single- and multiresolution: flattening all 42 loops made one translation unit
// compile for over a quarter of an hour. The other combinations run the baseline code, and every
// frame says which it ran (Frame::cpu_isa).
#pragma once

#include "cpu_isa.h"
#include "render_kernel.h"

namespace waveiso::cpu {

#ifdef WAVEISO_HAVE_AVX2_TWINS
// Fn with everything it calls inlined, compiled for AVX2 (cpu_isa.h says why so).
template <TileFn Fn>
[[gnu::target("avx2"), gnu::flatten]] std::int64_t avx2_twin(const TileJob& job, int tile) {
  return Fn(job, tile);
}
#endif

// Fn, or its AVX2 twin where isa asks for it.
template <TileFn Fn>
TileLoop for_isa(CpuIsa isa) {
#ifdef WAVEISO_HAVE_AVX2_TWINS
  if (isa == CpuIsa::kAvx2) return {&avx2_twin<Fn>, CpuIsa::kAvx2};
#endif
  (void)isa;
  return {Fn, CpuIsa::kBaseline};
}

template <int D, bool Lod, Composition C>
TileLoop select_finder(RootFinder f, CpuIsa isa) {
  switch (f) {
    case RootFinder::kLR81:
      if constexpr (C == Composition::kSB2) return for_isa<&exact_tile<D, Lod, C, RootFinder::kLR81>>(isa);
      else return {&exact_tile<D, Lod, C, RootFinder::kLR81>};
    case RootFinder::kMR07: return {&exact_tile<D, Lod, C, RootFinder::kMR07>};
    case RootFinder::kRegulaFalsi: return {&exact_tile<D, Lod, C, RootFinder::kRegulaFalsi>};
    case RootFinder::kSturm: return {&exact_tile<D, Lod, C, RootFinder::kSturm>};
  }
  return {};
}

template <int D, bool Lod>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, CpuIsa isa) {
  if (m == Method::kSampling) return for_isa<&sampling_tile<D, Lod>>(isa);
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
