// Change the scalar type of the core's value types (cells, segments, polynomials) coefficient by
// coefficient: float inputs into the exact reference type, or into the op-counting type.
#pragma once

#include "waveiso/poly/compose.h"
#include "waveiso/poly/polynomial.h"
#include "waveiso/spline/cell.h"

namespace waveiso::bench {

template <class To, Basis B, int D, class From, class F>
Trivariate<B, D, To> map_cell(const Trivariate<B, D, From>& in, F f) {
  Trivariate<B, D, To> out{};
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) out.c[i][j][k] = f(in.c[i][j][k]);
  return out;
}

template <class To, class From, class F>
CellSegment<To> map_segment(const CellSegment<From>& in, F f) {
  CellSegment<To> out{};
  for (int a = 0; a < 3; ++a) {
    out.u0[a] = f(in.u0[a]);
    out.u1[a] = f(in.u1[a]);
  }
  return out;
}

// Any of Bernstein, ScaledBernstein, Power.
template <class To, template <int, class> class Poly, int N, class From, class F>
Poly<N, To> map_poly(const Poly<N, From>& in, F f) {
  Poly<N, To> out{};
  for (int m = 0; m <= N; ++m) out[m] = f(in[m]);
  return out;
}

} // namespace waveiso::bench
