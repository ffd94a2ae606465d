// select_tile_fn<D>: the run-time choice of composition × root finder × method, dispatched once
// per frame into one of 21 instantiations of the tile loop (render_kernel.h).
#pragma once

#include "render_kernel.h"

namespace waveiso::cpu {

template <int D, Composition C>
TileFn select_finder(RootFinder f) {
  switch (f) {
    case RootFinder::kLR81: return &exact_tile<D, C, RootFinder::kLR81>;
    case RootFinder::kMR07: return &exact_tile<D, C, RootFinder::kMR07>;
    case RootFinder::kRegulaFalsi: return &exact_tile<D, C, RootFinder::kRegulaFalsi>;
    case RootFinder::kSturm: return &exact_tile<D, C, RootFinder::kSturm>;
  }
  return nullptr;
}

template <int D>
TileFn select_tile_fn(Composition c, RootFinder f, Method m) {
  if (m == Method::kSampling) return &sampling_tile<D>;
  switch (c) {
    case Composition::kNaive: return select_finder<D, Composition::kNaive>(f);
    case Composition::kPF: return select_finder<D, Composition::kPF>(f);
    case Composition::kSB0: return select_finder<D, Composition::kSB0>(f);
    case Composition::kSB1: return select_finder<D, Composition::kSB1>(f);
    case Composition::kSB2: return select_finder<D, Composition::kSB2>(f);
  }
  return nullptr;
}

} // namespace waveiso::cpu
