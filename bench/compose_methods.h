// The five composition methods of Table 1 as one compile-time family, for the benchmarks: the
// basis each method composes from, the composition alone (what Table 1 counts and times), names
// and the paper's numbers.
#pragma once

#include "waveiso/poly/compose.h"
#include "waveiso/spline/cell.h"

namespace waveiso::bench {

inline constexpr Composition kMethods[] = {Composition::kNaive, Composition::kPF, Composition::kSB0,
                                           Composition::kSB1, Composition::kSB2};

constexpr const char* method_name(Composition c) {
  switch (c) {
  case Composition::kNaive: return "naive";
  case Composition::kPF: return "PF";
  case Composition::kSB0: return "SB0";
  case Composition::kSB1: return "SB1";
  case Composition::kSB2: return "SB2";
  }
  return "?";
}

constexpr bool is_power_form(Composition c) {
  return c == Composition::kNaive || c == Composition::kPF;
}

// f(Composition constant) for each method, in Table 1's order.
template <class F>
void for_each_method(F&& f) {
  f.template operator()<Composition::kNaive>();
  f.template operator()<Composition::kPF>();
  f.template operator()<Composition::kSB0>();
  f.template operator()<Composition::kSB1>();
  f.template operator()<Composition::kSB2>();
}

// The cell in the basis that method C composes from (kCellScale3<D> times the polynomial).
template <Composition C, int D, class T>
auto transform_for(const BSplineCell<D, T>& cell) {
  if constexpr (is_power_form(C)) return to_power(cell);
  else return to_scaled_bernstein(cell);
}

template <Composition C, int D, class T>
using TransformedCell = decltype(transform_for<C>(BSplineCell<D, T>{}));

// The composition alone, on a cell already in the method's basis: what Table 1 measures.
template <Composition C, class Cell, class T>
auto compose_only(const Cell& cell, const CellSegment<T>& seg) {
  if constexpr (C == Composition::kNaive) return compose_naive(cell, seg);
  else if constexpr (C == Composition::kPF) return compose_power_form(cell, seg);
  else if constexpr (C == Composition::kSB0) return compose_scaled_bernstein<0>(cell, seg);
  else if constexpr (C == Composition::kSB1) return compose_scaled_bernstein<1>(cell, seg);
  else return compose_scaled_bernstein<2>(cell, seg);
}

// Table 1 of the paper (GTX 285, CUDA 2.x; the degree is not stated, the counts fit D = 3).
struct PaperTable1 {
  int mul, add, reg;
  double time, mse;
};

constexpr PaperTable1 paper_table1(Composition c) {
  switch (c) {
  case Composition::kNaive: return {1839, 990, 135, 1.0, 162.3};
  case Composition::kPF: return {234, 360, 27, 3.6e-3, 22.6};
  case Composition::kSB0: return {741, 483, 72, 26e-3, 5.15};
  case Composition::kSB1: return {687, 490, 60, 23e-3, 4.78};
  case Composition::kSB2: return {720, 558, 66, 22e-3, 4.78};
  }
  return {};
}

} // namespace waveiso::bench
