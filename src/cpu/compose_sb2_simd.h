// SB2 composition of a transformed cell with 4-wide vectors (CPU only): the per-ray step of the
// cell cache (transformed_cell_cache.h) for tri-quadratic and tri-cubic cells, where it is
// the largest part of a frame (35 % of a tri-cubic Bucky frame in scalar code, perf).
//
// It computes exactly what compose_transformed<kSB2, D> (poly/compose.h) computes, in the same
// order, with one output coefficient per vector lane:
//   z  f_ij[b] = sum_k c_ijk · Pz[k][b]          one lane per b;
//   y  f_i[a+b] += f_ij[k][a] · Py[k][b]          for k, then a: the vector Py[k] moved up by a
//                                                 lanes (precomputed per ray) into a 2-vector
//                                                 accumulator;
//   x  as axis_recursive, per k: f <- f · q~ (f·q0 plus f moved up a lane, times q1), then
//      f[a+b] += f_k[a] · u~^k[b] for a: u~^k moved up by a lanes, into 2 (D = 2) or 3 (D = 3)
//      vectors.
// Each lane sees the scalar code's products and sums in the scalar code's order; where the
// scalar code takes a product alone (a first write, the two ends of f · q~), the vector code adds
// a zero to it, which can differ only in the sign of an exact zero, and no root finder tells
// those apart. (A cell with an infinite coefficient gives NaN in more lanes than the scalar code:
// a product with a zero lane; Volume rejects NaN and Inf samples, so only samples near the float
// range's end, overflowing in the transform, could make one.) tests/cpp/test_compose_simd
// checks the results bitwise on random cells, tests/cpp/test_cell_cache the frames. This needs
// products and sums rounded one by one, not fused: the CPU code is compiled with
// -ffp-contract=off (CMakeLists.txt, waveiso::core).
//
// The vectors are GCC/Clang vector extensions, no intrinsics: SSE2 on x86-64 (the portable
// build's baseline; what was measured), NEON on ARM (the same code; neither built nor measured
// here). A 4-wide vector holds a tri-cubic row (4 coefficients) and a
// tri-quadratic one (3, and a zero lane).
#pragma once

#include <utility>

#include "waveiso/poly/compose.h"

namespace waveiso::cpu {

// __builtin_shufflevector: GCC 12 and Clang; older compilers take the scalar composition.
#if defined(__GNUC__) && defined(__has_builtin)
#if __has_builtin(__builtin_shufflevector)
#define WAVEISO_HAVE_SIMD_SB2 1
#endif
#endif

#ifdef WAVEISO_HAVE_SIMD_SB2

namespace simd {

typedef float F4 __attribute__((vector_size(16)));

inline F4 broadcast(float x) { return F4{x, x, x, x}; }

// lanes b = 0..D of a basis-product row (zero beyond)
template <int D>
inline F4 row(const float (&p)[D + 1]) {
  if constexpr (D == 3) return F4{p[0], p[1], p[2], p[3]};
  else return F4{p[0], p[1], p[2], 0.0f};
}

// v moved up by A lanes across (lo, hi): lanes 0..3 and 4..7 of the 8-lane sequence with
// v[0] at lane A, zeros elsewhere.
template <int A>
inline void shifted(F4 v, F4& lo, F4& hi) {
  const F4 z = {0, 0, 0, 0};
  if constexpr (A == 0) {
    lo = v;
    hi = z;
  } else if constexpr (A == 1) {
    lo = __builtin_shufflevector(v, z, 4, 0, 1, 2);
    hi = __builtin_shufflevector(v, z, 3, 4, 4, 4);
  } else if constexpr (A == 2) {
    lo = __builtin_shufflevector(v, z, 4, 4, 0, 1);
    hi = __builtin_shufflevector(v, z, 2, 3, 4, 4);
  } else {
    lo = __builtin_shufflevector(v, z, 4, 4, 4, 0);
    hi = __builtin_shufflevector(v, z, 1, 2, 3, 4);
  }
}

template <int D, int... A>
inline void shifted_rows(F4 v, F4 (&lo)[D + 1], F4 (&hi)[D + 1], std::integer_sequence<int, A...>) {
  (shifted<A>(v, lo[A], hi[A]), ...);
}

// v[0..V) moved up by one lane across the vectors: lane m takes lane m - 1, lane 0 a zero.
template <int V>
inline void up_one_lane(const F4 (&v)[V], F4 (&out)[V]) {
  out[0] = __builtin_shufflevector(v[0], F4{0, 0, 0, 0}, 4, 0, 1, 2);
  if constexpr (V > 1) out[1] = __builtin_shufflevector(v[0], v[1], 3, 4, 5, 6);
  if constexpr (V > 2) out[2] = __builtin_shufflevector(v[1], v[2], 3, 4, 5, 6);
}

// detail::axis_recursive<D, 2D>(F, u0, u1, out) lane by lane: the x axis of the composition.
// F[k] holds f_k's 2D + 1 coefficients in two vectors, zero in the lanes beyond (the y step's
// accumulators are); the result's 3D + 1 coefficients need V = 2 (D = 2) or 3 (D = 3) vectors.
template <int D>
WAVEISO_INLINE void x_step(const F4 (&F)[D + 1][2], float u0, float u1, float (&out)[3 * D + 1]) {
  constexpr int M = 2 * D, V = (3 * D + 1 + 3) / 4;
  const float q0 = 1.0f - u0, q1 = 1.0f - u1;
  const F4 vq0 = broadcast(q0), vq1 = broadcast(q1), z = {0, 0, 0, 0};
  F4 o[V];
  o[0] = F[0][0];
  o[1] = F[0][1];
  if constexpr (V > 2) o[2] = z;
  float up[D + 1]; // u~^k, degree k
  WAVEISO_UNROLL
  for (int k = 1; k <= D; ++k) {
    detail::next_power<D>(k, u0, u1, up);
    // o <- o · q~: lane m is o[m]·q0 + o[m-1]·q1 (vectors beyond degree M + k stay zero)
    F4 below[V];
    up_one_lane<V>(o, below);
    WAVEISO_UNROLL
    for (int v = 0; v < V; ++v)
      if (4 * v <= M + k) o[v] = o[v] * vq0 + below[v] * vq1;
    // o[a + b] += F_k[a] · up[b], a ascending: up moved up by a lanes
    F4 u = z;
    WAVEISO_UNROLL
    for (int b = 0; b <= k; ++b) u[b] = up[b];
    F4 shifted_lo[4], shifted_hi[4]; // u moved up by s = 0..3 lanes across two vectors
    shifted_rows<3>(u, shifted_lo, shifted_hi, std::make_integer_sequence<int, 4>{});
    WAVEISO_UNROLL
    for (int a = 0; a <= M; ++a) {
      const F4 f = broadcast(F[k][a / 4][a % 4]);
      const int v = a / 4, s = a % 4;
      o[v] = o[v] + f * shifted_lo[s];
      if (s + k >= 4) o[v + 1] = o[v + 1] + f * shifted_hi[s]; // lanes a..a+k reach vector v + 1
    }
  }
  WAVEISO_UNROLL
  for (int m = 0; m <= 3 * D; ++m) out[m] = o[m / 4][m % 4];
}

} // namespace simd

// compose_transformed<Composition::kSB2, D>(t, seg, 0) for D = 2, 3 (see above).
template <int D>
inline Bernstein<3 * D, float> compose_sb2_simd(const ScaledBernsteinCell<D, float>& t,
                                                const CellSegment<float>& seg) {
  static_assert(D == 2 || D == 3);
  using simd::F4;
  float Pz[D + 1][D + 1], Py[D + 1][D + 1];
  detail::basis_products<D>(seg.u0[2], seg.u1[2], Pz);
  detail::basis_products<D>(seg.u0[1], seg.u1[1], Py);
  F4 pz[D + 1], py_lo[D + 1][D + 1], py_hi[D + 1][D + 1]; // py_*[k][a]: Py[k] moved up by a lanes
  WAVEISO_UNROLL
  for (int k = 0; k <= D; ++k) {
    pz[k] = simd::row<D>(Pz[k]);
    simd::shifted_rows<D>(simd::row<D>(Py[k]), py_lo[k], py_hi[k], std::make_integer_sequence<int, D + 1>{});
  }
  F4 fi[D + 1][2]; // f_i: lanes 0..2D over two vectors
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    F4 fij[D + 1];
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      F4 o = simd::broadcast(t.c[i][j][0]) * pz[0];
      WAVEISO_UNROLL
      for (int k = 1; k <= D; ++k) o = o + simd::broadcast(t.c[i][j][k]) * pz[k];
      fij[j] = o;
    }
    F4 lo = {0, 0, 0, 0}, hi = {0, 0, 0, 0};
    WAVEISO_UNROLL
    for (int k = 0; k <= D; ++k) {
      WAVEISO_UNROLL
      for (int a = 0; a <= D; ++a) {
        const F4 f = simd::broadcast(fij[k][a]);
        lo = lo + f * py_lo[k][a];
        if (a + D >= 4) hi = hi + f * py_hi[k][a]; // lanes 4.. reached only from a = 4 - D on
      }
    }
    fi[i][0] = lo;
    fi[i][1] = hi;
  }
  ScaledBernstein<3 * D, float> f{};
  simd::x_step<D>(fi, seg.u0[0], seg.u1[0], f.c);
  return minus_iso<D>(unscale(f), 0.0f);
}

#endif

} // namespace waveiso::cpu
