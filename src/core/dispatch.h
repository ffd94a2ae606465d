// From a run-time choice to a compile-time one: with_degree(d, f) calls
// f(std::integral_constant<int, D>{}) for the degree d, and with_composition and
// with_root_finder do the same for those enums, so that each choice is one switch, here, and the
// code that needs a template instance per choice says only which template (STYLE B4.3):
//
//   const TileLoop loop = with_degree(degree, [&](auto d) { return select_tile_fn<d.value>(...); });
//
// Host code only; a value outside the enum, or a degree outside 1..3, throws
// std::invalid_argument (the bindings turn it into a ValueError). The CUDA backend's selection of
// compositions (render_kernel.cuh) keeps its own switch: a build may compile SB2 alone, and these
// instantiate f for every value.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>

#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

namespace waveiso {

template <class F>
decltype(auto) with_degree(int degree, F&& f) {
  switch (degree) {
    case 1: return f(std::integral_constant<int, 1>{});
    case 2: return f(std::integral_constant<int, 2>{});
    case 3: return f(std::integral_constant<int, 3>{});
  }
  throw std::invalid_argument("degree must be 1, 2 or 3, found " + std::to_string(degree));
}

template <class F>
decltype(auto) with_composition(Composition c, F&& f) {
  using C = Composition;
  switch (c) {
    case C::kNaive: return f(std::integral_constant<C, C::kNaive>{});
    case C::kPF: return f(std::integral_constant<C, C::kPF>{});
    case C::kSB0: return f(std::integral_constant<C, C::kSB0>{});
    case C::kSB1: return f(std::integral_constant<C, C::kSB1>{});
    case C::kSB2: return f(std::integral_constant<C, C::kSB2>{});
  }
  throw std::invalid_argument("unknown composition " + std::to_string(int(c)));
}

template <class F>
decltype(auto) with_root_finder(RootFinder r, F&& f) {
  using R = RootFinder;
  switch (r) {
    case R::kLR81: return f(std::integral_constant<R, R::kLR81>{});
    case R::kMR07: return f(std::integral_constant<R, R::kMR07>{});
    case R::kRegulaFalsi: return f(std::integral_constant<R, R::kRegulaFalsi>{});
    case R::kSturm: return f(std::integral_constant<R, R::kSturm>{});
  }
  throw std::invalid_argument("unknown root finder " + std::to_string(int(r)));
}

} // namespace waveiso
