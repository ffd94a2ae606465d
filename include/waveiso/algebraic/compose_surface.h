// Composition of a single algebraic surface with a ray segment (paper §3.2 applied to §4.1): the
// univariate polynomial g(s) = f(p0 + s·(p1 - p0)), s in [0, 1], in scaled Bernstein form, which
// unscale() turns into what the root finders take. p0 and p1 are the segment's end points in box
// coordinates (surface.h), the ray clipped to the box; f is read in power form there.
//
// Along the segment each axis is linear, x(s) = x0 (1-s) + x1 s, with the scaled Bernstein
// sequence x~ = [x0, x1]; the constant 1 = (1-s) + s has w~ = [1, 1]. A monomial x^i is the
// convolution power x~^i [SR03], and multiplying by w~ (degree elevation) costs additions only.
// Two exact methods, both nested x, then y, then z as eq. (3) nests a cell's sums:
//
//   kHomogeneous ("homogeneous")  degree N = d, the total degree of f, the true degree of g:
//       every monomial is homogenised to degree d with w,
//           g~ = sum_m w~^(d-m) * F~_m,  F~_m = sum_{i+j+k=m} a_ijk x~^i * y~^j * z~^k,
//       and summed Horner-like, g~ <- g~ * w~ + F~_m for m = 0..d (d(d+1)/2 additions in all),
//       each term of degree m added into g~ at step m (no F~_m is stored). No degree is
//       wasted: a sphere composes to degree 2.
//   kTensor ("tensor")  eq. (3) with the whole box as one cell of degree D (the largest axis
//       degree): each axis homogenised to degree D on its own, so that the monomials of f are
//       x~^i * w~^(D-i) * y~^j * w~^(D-j) * z~^k * w~^(D-k), degree N = 3D >= d, summed by the
//       paper's per-axis recursion (SB0), here with w~ for q~ and x~ for u~:
//           f_ij = (..(a_ij0 w~ + a_ij1 z~) w~ + ..) + a_ijD z~^D,  f_i = same over j,  g = same over i.
//       At D = 1 (8 coefficients) the dense form with precomputed products x~^k * w~^(1-k)
//       (SB2) is cheaper. The Figure 4 surfaces are tri-linear, tri-quadratic and tri-cubic, where
//       3D = d; elsewhere g~ is a degree-elevated form of the same polynomial.
//
// The exponents of f are data, but their bounds are not. Up to D = kMaxUnrolledDegree (3: the
// paper's degrees and the Figure 4 surfaces) every loop runs to a compile-time bound (N, D), so
// that it unrolls into straight-line code with the partial sums in registers and skips at
// compile time what the bounds exclude. From D = 2 on, the surface's masks also skip what has
// no term (tensor: every i, (i, j) and k; homogeneous: every degree m, then each monomial by its
// bit in one word): the same branches for every ray, so they are predicted, and a
// sparse f (the Figure 4 surfaces have 5 or 6 terms) costs a fraction of a dense one. Beyond
// D = 3, the *_dynamic variants run the same sums with run-time bounds: unrolled, their code
// would grow with D^5 (compile times of many minutes) for degrees that are rare. Which form costs
// least per ray was measured in the renderer's frames (bench/surface_bench times the frames).
// Only products and sums of the end-point coordinates occur; tests/cpp/test_algebraic.cpp checks
// every variant against exact rationals. Nothing is allocated.
#pragma once

#include "waveiso/algebraic/surface.h"
#include "waveiso/poly/polynomial.h"

namespace waveiso {

enum class SurfaceComposition { kHomogeneous, kTensor };

// The homogeneous composition and its helpers are inlined into the ray's trace: out of line
// (GCC's choice for these large bodies) the power tables and the result passed through memory on
// every ray, and the Figure 4 (c) frame at 512² took 48 ms instead of 44 ms. The same holds for
// the tensor form since the per-pixel code moved into surface_pixel.h: the (a) frame at 512²
// takes 26.0 ms inlined, 27.3 ms out of line. (Under nvcc, inlining left the LR81, MR07 and RF
// tensor kernels within 3 registers and grew the Sturm ones' stack frames, BENCHMARKS.md; their
// GPU timing awaits a GPU.) WAVEISO_INLINE: core/config.h.

// Largest tensor degree D composed by fully unrolled code (see above).
inline constexpr int kMaxUnrolledDegree = 3;

// Degree of the univariate polynomial that composition C produces for surface s.
WAVEISO_HD inline int composed_degree(SurfaceComposition c, const SurfaceView& s) {
  return c == SurfaceComposition::kHomogeneous ? s.degree : 3 * s.tensor_degree;
}

namespace detail {

// pw[e][0..e] = x~^e for e = 0..D.
template <int D, class T>
WAVEISO_HD WAVEISO_INLINE void linear_powers(const T& x0, const T& x1, T (&pw)[D + 1][D + 1]) {
  pw[0][0] = T(1);
  WAVEISO_UNROLL
  for (int e = 1; e <= D; ++e) {
    pw[e][e] = pw[e - 1][e - 1] * x1;
    WAVEISO_UNROLL
    for (int m = e - 1; m >= 1; --m) pw[e][m] = pw[e - 1][m] * x0 + pw[e - 1][m - 1] * x1;
    pw[e][0] = pw[e - 1][0] * x0;
  }
}

// P[k][0..D] = x~^k * w~^(D-k) for k = 0..D (degree D each), built degree by degree:
// P_(e+1)[e+1] = P_e[e] * x~ and P_(e+1)[k] = P_e[k] * w~ (additions) for k <= e.
template <int D, class T>
WAVEISO_HD inline void monomial_products(const T& x0, const T& x1, T (&P)[D + 1][D + 1]) {
  P[0][0] = T(1);
  WAVEISO_UNROLL
  for (int e = 0; e < D; ++e) {
    P[e + 1][e + 1] = P[e][e] * x1;
    WAVEISO_UNROLL
    for (int m = e; m >= 1; --m) P[e + 1][m] = P[e][m] * x0 + P[e][m - 1] * x1;
    P[e + 1][0] = P[e][0] * x0;
    WAVEISO_UNROLL
    for (int k = 0; k <= e; ++k) {
      P[k][e + 1] = P[k][e];
      WAVEISO_UNROLL
      for (int m = e; m >= 1; --m) P[k][m] = P[k][m] + P[k][m - 1];
    }
  }
}

// h <- h * w~: degree n -> n + 1 (h holds at least n + 2 entries). The loop's bound is fixed, so
// that with n a constant (an unrolled loop's index) it unrolls into n additions.
template <class T>
WAVEISO_HD WAVEISO_INLINE void times_w(T* h, int n) {
  h[n + 1] = h[n];
  WAVEISO_UNROLL
  for (int r = 3 * kMaxUnrolledDegree; r >= 1; --r) {
    if (r > n) continue;
    h[r] = h[r] + h[r - 1];
  }
}

// out[0..A+B] += a[0..A] * b[0..B]
template <int A, int B, class T>
WAVEISO_HD inline void add_product(const T* a, const T* b, T* out) {
  WAVEISO_UNROLL
  for (int u = 0; u <= A; ++u) {
    WAVEISO_UNROLL
    for (int v = 0; v <= B; ++v) out[u + v] = out[u + v] + a[u] * b[v];
  }
}

} // namespace detail

// kHomogeneous, for a surface of total degree N whose axis degrees are at most D: Horner in w~
// over the degrees m = 0..N, each term a·x~^i·y~^j·z~^k of degree m added straight into g~ as
// (a·x~^i * y~^j) * z~^k, so that no per-degree sums F~_m are stored. The skips on i, j, k
// below are compile-time once the loops are unrolled; those on the masks are the surface's.
// Precondition: N == s.degree, D == s.tensor_degree (renderers dispatch on both).
template <int N, int D, class T>
WAVEISO_HD WAVEISO_INLINE ScaledBernstein<N, T> compose_homogeneous(const SurfaceView& s, const T (&p0)[3],
                                                           const T (&p1)[3]) {
  static_assert(D >= 1 && D <= kMaxUnrolledDegree && D <= N && N <= 3 * D);
  T px[D + 1][D + 1], py[D + 1][D + 1], pz[D + 1][D + 1];
  detail::linear_powers<D>(p0[0], p1[0], px);
  detail::linear_powers<D>(p0[1], p1[1], py);
  detail::linear_powers<D>(p0[2], p1[2], pz);
  ScaledBernstein<N, T> g{}; // degree m after step m
  // One word tested at constant bit positions, where per-(i, j) masks cost a load and a shift
  // per test (one per monomial of each degree the surface has: 15 per ray for Figure 4 (b);
  // BENCHMARKS.md, Figure 4).
  const std::uint64_t terms = s.term_mask;
  WAVEISO_UNROLL
  for (int m = 0; m <= N; ++m) {
    if (m > 0) detail::times_w(g.c, m - 1);
    if (!((s.degree_mask >> m) & 1u)) continue;
    WAVEISO_UNROLL
    for (int i = 0; i <= D; ++i) {
      if (i > m) continue;
      WAVEISO_UNROLL
      for (int j = 0; j <= D; ++j) {
        const int k = m - i - j;
        if (k < 0 || k > D || !((terms >> term_bit(i, j, k)) & 1u)) continue;
        const T a = T(s.power[i][j][k]);
        T xy[2 * D + 1]; // a·x~^i * y~^j
        WAVEISO_UNROLL
        for (int u = 0; u <= 2 * D; ++u) xy[u] = T(0);
        WAVEISO_UNROLL
        for (int u = 0; u <= D; ++u) {
          if (u > i) continue;
          const T au = a * px[i][u];
          WAVEISO_UNROLL
          for (int v = 0; v <= D; ++v) {
            if (v > j) continue;
            xy[u + v] = xy[u + v] + au * py[j][v];
          }
        }
        WAVEISO_UNROLL
        for (int u = 0; u <= 2 * D; ++u) {
          if (u > i + j) continue;
          WAVEISO_UNROLL
          for (int v = 0; v <= D; ++v) {
            if (v > k) continue;
            g[u + v] = g[u + v] + xy[u] * pz[k][v];
          }
        }
      }
    }
  }
  return g;
}

// kTensor. Precondition: D == s.tensor_degree.
template <int D, class T>
WAVEISO_HD WAVEISO_INLINE ScaledBernstein<3 * D, T> compose_tensor(const SurfaceView& s, const T (&p0)[3],
                                                          const T (&p1)[3]) {
  static_assert(D >= 1 && D <= kMaxUnrolledDegree);
  ScaledBernstein<3 * D, T> g{};
  if constexpr (D == 1) { // dense, with the products P[k] = x~^k * w~^(1-k) precomputed (SB2)
    T Px[2][2], Py[2][2], Pz[2][2];
    detail::monomial_products<1>(p0[0], p1[0], Px);
    detail::monomial_products<1>(p0[1], p1[1], Py);
    detail::monomial_products<1>(p0[2], p1[2], Pz);
    WAVEISO_UNROLL
    for (int i = 0; i <= 1; ++i) {
      T fi[3] = {};
      WAVEISO_UNROLL
      for (int j = 0; j <= 1; ++j) {
        T fij[2] = {};
        WAVEISO_UNROLL
        for (int k = 0; k <= 1; ++k) {
          const T a = T(s.power[i][j][k]);
          fij[0] = fij[0] + a * Pz[k][0];
          fij[1] = fij[1] + a * Pz[k][1];
        }
        detail::add_product<1, 1>(fij, Py[j], fi);
      }
      detail::add_product<2, 1>(fi, Px[i], g.c);
    }
  } else { // the per-axis recursion (SB0), skipping absent terms
    T px[D + 1][D + 1], py[D + 1][D + 1], pz[D + 1][D + 1];
    detail::linear_powers<D>(p0[0], p1[0], px);
    detail::linear_powers<D>(p0[1], p1[1], py);
    detail::linear_powers<D>(p0[2], p1[2], pz);
    WAVEISO_UNROLL
    for (int i = 0; i <= D; ++i) { // g: degree 2D + i after row i
      if (i > 0) detail::times_w(g.c, 2 * D + i - 1);
      if (!((s.row_mask >> i) & 1u)) continue;
      T fi[2 * D + 1] = {}; // degree D + j after column j
      WAVEISO_UNROLL
      for (int j = 0; j <= D; ++j) {
        if (j > 0) detail::times_w(fi, D + j - 1);
        const unsigned mask = s.k_mask[i][j];
        if (!mask) continue;
        T fij[D + 1] = {}; // degree k after term k
        WAVEISO_UNROLL
        for (int k = 0; k <= D; ++k) {
          if (k > 0) detail::times_w(fij, k - 1);
          if (!((mask >> k) & 1u)) continue;
          const T a = T(s.power[i][j][k]);
          WAVEISO_UNROLL
          for (int u = 0; u <= D; ++u) {
            if (u > k) continue;
            fij[u] = fij[u] + a * pz[k][u];
          }
        }
        WAVEISO_UNROLL
        for (int u = 0; u <= D; ++u) {
          WAVEISO_UNROLL
          for (int v = 0; v <= D; ++v) {
            if (v > j) continue;
            fi[u + v] = fi[u + v] + fij[u] * py[j][v];
          }
        }
      }
      WAVEISO_UNROLL
      for (int u = 0; u <= 2 * D; ++u) {
        WAVEISO_UNROLL
        for (int v = 0; v <= D; ++v) {
          if (v > i) continue;
          g[u + v] = g[u + v] + fi[u] * px[i][v];
        }
      }
    }
  }
  return g;
}

// kHomogeneous with run-time loop bounds (the surface's axis degrees), for any D.
// Precondition: N == s.degree.
template <int N, class T>
WAVEISO_HD inline ScaledBernstein<N, T> compose_homogeneous_dynamic(const SurfaceView& s, const T (&p0)[3],
                                                                   const T (&p1)[3]) {
  static_assert(N >= 1 && N <= kMaxSurfaceDegree);
  constexpr int E = N < kMaxAxisDegree ? N : kMaxAxisDegree; // no exponent exceeds either
  T pw[3][E + 1][E + 1];
  for (int a = 0; a < 3; ++a) { // pw[a][e] = x~^e, as linear_powers
    pw[a][0][0] = T(1);
    for (int e = 1; e <= s.axis_degree[a]; ++e) {
      pw[a][e][e] = pw[a][e - 1][e - 1] * p1[a];
      for (int m = e - 1; m >= 1; --m) pw[a][e][m] = pw[a][e - 1][m] * p0[a] + pw[a][e - 1][m - 1] * p1[a];
      pw[a][e][0] = pw[a][e - 1][0] * p0[a];
    }
  }
  T F[(N + 1) * (N + 2) / 2] = {};
  for (int i = 0; i <= s.axis_degree[0]; ++i) {
    if (!((s.row_mask >> i) & 1u)) continue;
    for (int j = 0; j <= s.axis_degree[1]; ++j) {
      const unsigned mask = s.k_mask[i][j];
      if (!mask) continue;
      T xy[2 * E + 1] = {};
      for (int u = 0; u <= i; ++u)
        for (int v = 0; v <= j; ++v) xy[u + v] = xy[u + v] + pw[0][i][u] * pw[1][j][v];
      for (int k = 0; k <= s.axis_degree[2]; ++k) {
        if (!((mask >> k) & 1u)) continue;
        const T a = T(s.power[i][j][k]);
        T* row = F + (i + j + k) * (i + j + k + 1) / 2;
        for (int u = 0; u <= i + j; ++u) {
          const T c = a * xy[u];
          for (int v = 0; v <= k; ++v) row[u + v] = row[u + v] + c * pw[2][k][v];
        }
      }
    }
  }
  ScaledBernstein<N, T> g{};
  g[0] = F[0];
  for (int m = 1; m <= N; ++m) {
    g[m] = g[m - 1];
    for (int r = m - 1; r >= 1; --r) g[r] = g[r] + g[r - 1];
    if (!((s.degree_mask >> m) & 1u)) continue;
    for (int u = 0; u <= m; ++u) g[u] = g[u] + F[m * (m + 1) / 2 + u];
  }
  return g;
}

// kTensor with run-time loops (left to the compiler's own unrolling). Precondition: D == s.tensor_degree.
template <int D, class T>
WAVEISO_HD inline ScaledBernstein<3 * D, T> compose_tensor_dynamic(const SurfaceView& s, const T (&p0)[3],
                                                                  const T (&p1)[3]) {
  static_assert(D >= 1 && D <= kMaxAxisDegree);
  T Px[D + 1][D + 1], Py[D + 1][D + 1], Pz[D + 1][D + 1];
  detail::monomial_products<D>(p0[0], p1[0], Px);
  detail::monomial_products<D>(p0[1], p1[1], Py);
  detail::monomial_products<D>(p0[2], p1[2], Pz);
  ScaledBernstein<3 * D, T> g{};
  for (int i = 0; i <= D; ++i) {
    if (!((s.row_mask >> i) & 1u)) continue;
    T fi[2 * D + 1] = {};
    for (int j = 0; j <= D; ++j) {
      const unsigned mask = s.k_mask[i][j];
      if (!mask) continue;
      T fij[D + 1] = {};
      for (int k = 0; k <= D; ++k) {
        if (!((mask >> k) & 1u)) continue;
        const T a = T(s.power[i][j][k]);
        for (int u = 0; u <= D; ++u) fij[u] = fij[u] + a * Pz[k][u];
      }
      for (int u = 0; u <= D; ++u)
        for (int v = 0; v <= D; ++v) fi[u + v] = fi[u + v] + fij[u] * Py[j][v];
    }
    for (int u = 0; u <= 2 * D; ++u)
      for (int v = 0; v <= D; ++v) g[u + v] = g[u + v] + fi[u] * Px[i][v];
  }
  return g;
}

} // namespace waveiso
