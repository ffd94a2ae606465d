// SB2 composition of a transformed cell with 4-wide vectors (CPU only): the per-ray step of the
// cell cache (transformed_cell_cache.h) for tri-quadratic and tri-cubic cells, where it is
// the largest part of a frame (35 % of a tri-cubic Bucky frame in scalar code, perf).
//
// It computes exactly what compose_transformed<kSB2, D> (poly/compose.h) computes, in the same
// order, in two lane layouts:
//   z  f_ij[b] = sum_k c_ijk · Pz[k][b]           one lane per i (the cell is stored so:
//   y  f_i[a+b] += f_ij[a] · Py[j][b], j, then a   LaneCell), each Pz, Py broadcast once;
//   x  as axis_recursive, per k: f <- f · q~ (f·q0 plus f moved up a lane, times q1), then
//      f[a+b] += f_k[a] · u~^k[b] for a: one lane per coefficient (f_i transposed), u~^k moved
//      up by a lanes, into 2 (D = 2) or 3 (D = 3) vectors.
// Lanes per i make the z and y steps (three quarters of the multiplications) free of shuffles;
// against one lane per coefficient there too, a tri-cubic Bucky frame took 4.5 % less time and a
// tri-quadratic one 3.6 % (single thread, 5 alternating runs).
// Each lane sees the scalar code's products and sums in the scalar code's order; where the
// scalar x step takes a product alone (the two ends of f · q~), the vector code adds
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
// F[k] holds f_k's 2D + 1 coefficients in two vectors, zero in the lanes beyond (the transpose
// of the y step's result puts them there); the result's 3D + 1 coefficients need V = 2 (D = 2)
// or 3 (D = 3) vectors.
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

// A scaled Bernstein cell stored for the y and z steps: c[j][k] holds the coefficients c_ijk of
// i = 0..D in its lanes (zero in lane 3 for D = 2). The cell cache keeps cells in this layout, so
// that the transpose is paid once per cell, not once per ray.
template <int D>
struct LaneCell {
  simd::F4 c[D + 1][D + 1];
};

template <int D>
inline LaneCell<D> lane_cell(const ScaledBernsteinCell<D, float>& t) {
  LaneCell<D> l;
  for (int j = 0; j <= D; ++j)
    for (int k = 0; k <= D; ++k) {
      l.c[j][k] = simd::F4{0, 0, 0, 0};
      for (int i = 0; i <= D; ++i) l.c[j][k][i] = t.c[i][j][k];
    }
  return l;
}

namespace simd {

// The 4×4 transpose of rows a, b, c, d.
inline void transpose(F4 a, F4 b, F4 c, F4 d, F4& r0, F4& r1, F4& r2, F4& r3) {
  const F4 t0 = __builtin_shufflevector(a, b, 0, 4, 1, 5), t1 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
  const F4 t2 = __builtin_shufflevector(c, d, 0, 4, 1, 5), t3 = __builtin_shufflevector(c, d, 2, 6, 3, 7);
  r0 = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  r1 = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  r2 = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  r3 = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}

} // namespace simd

// compose_transformed<Composition::kSB2, D>(t, seg, 0) for D = 2, 3, from t in lane layout.
// The z and y steps run with one lane per i: detail::axis_precomputed's loops, in its order and
// with its first writes, for the D + 1 values of i at once, and each basis product broadcast
// once per ray. Then f_i is transposed to one lane per coefficient for the x step (see the top).
template <int D>
inline Bernstein<3 * D, float> compose_sb2_simd(const LaneCell<D>& t, const CellSegment<float>& seg) {
  static_assert(D == 2 || D == 3);
  using simd::F4;
  float Pz[D + 1][D + 1], Py[D + 1][D + 1];
  detail::basis_products<D>(seg.u0[2], seg.u1[2], Pz);
  detail::basis_products<D>(seg.u0[1], seg.u1[1], Py);
  // z: f_ij[b] = sum_k c_ijk · Pz[k][b]
  F4 fij[D + 1][D + 1];
  WAVEISO_UNROLL
  for (int b = 0; b <= D; ++b) {
    const F4 p0 = simd::broadcast(Pz[0][b]);
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) fij[j][b] = t.c[j][0] * p0;
  }
  WAVEISO_UNROLL
  for (int k = 1; k <= D; ++k) {
    WAVEISO_UNROLL
    for (int b = 0; b <= D; ++b) {
      const F4 p = simd::broadcast(Pz[k][b]);
      WAVEISO_UNROLL
      for (int j = 0; j <= D; ++j) fij[j][b] = fij[j][b] + t.c[j][k] * p;
    }
  }
  // y: f_i[a + b] = sum_j f_ij[a] · Py[j][b], j then a ascending
  F4 py[D + 1][D + 1];
  WAVEISO_UNROLL
  for (int j = 0; j <= D; ++j) {
    WAVEISO_UNROLL
    for (int b = 0; b <= D; ++b) py[j][b] = simd::broadcast(Py[j][b]);
  }
  F4 fy[2 * D + 1];
  WAVEISO_UNROLL
  for (int j = 0; j <= D; ++j) {
    WAVEISO_UNROLL
    for (int a = 0; a <= D; ++a) {
      WAVEISO_UNROLL
      for (int b = 0; b <= D; ++b) {
        if (j == 0 && (a == 0 || b == D)) fy[a + b] = fij[j][a] * py[j][b]; // first write
        else fy[a + b] = fy[a + b] + fij[j][a] * py[j][b];
      }
    }
  }
  // one lane per coefficient: fi[i][0] lanes 0..3, fi[i][1] lanes 4..2D, zeros beyond
  const F4 z = {0, 0, 0, 0};
  F4 fi[4][2];
  simd::transpose(fy[0], fy[1], fy[2], fy[3], fi[0][0], fi[1][0], fi[2][0], fi[3][0]);
  if constexpr (D == 3) simd::transpose(fy[4], fy[5], fy[6], z, fi[0][1], fi[1][1], fi[2][1], fi[3][1]);
  else simd::transpose(fy[4], z, z, z, fi[0][1], fi[1][1], fi[2][1], fi[3][1]);
  F4 x_in[D + 1][2]; // the rows of i = 0..D (a copy the compiler drops)
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    x_in[i][0] = fi[i][0];
    x_in[i][1] = fi[i][1];
  }
  ScaledBernstein<3 * D, float> f{};
  simd::x_step<D>(x_in, seg.u0[0], seg.u1[0], f.c);
  return minus_iso<D>(unscale(f), 0.0f);
}

#endif

} // namespace waveiso::cpu
