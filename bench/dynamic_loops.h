// The paper's "straightforward implementation" (§3.6), kept only to measure its unrolling factor
// (81x on a GTX 285 for tri-cubic composition and root finding).
//
// dynamic_pipeline is SB2 composition, conversion to Bernstein form, the isovalue shift and LR81,
// with the degree a run-time value: arrays are sized for the largest degree and every loop bound
// depends on it, so no loop can be unrolled and indexed arrays cannot live in registers (on a GPU
// they go to local memory). It performs exactly the arithmetic of templated_pipeline, the same
// steps built from the core's templates (unroll_bench checks that both compositions count the
// same operations and that both find the same roots), so the time ratio measures loop and
// addressing overhead alone. Never use it elsewhere: the core is templated on the degree for this
// very reason (DESIGN §3).
#pragma once

#include "waveiso/core/binomial.h"
#include "waveiso/core/config.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/lr81.h"

namespace waveiso::bench {

// The pipeline the factor is measured on, from the core's templates: kCellScale3<D> · (f(s) - iso)
// by SB2 from a scaled Bernstein cell, then LR81. `shift` is iso · kCellScale3<D>.
template <int D, class T>
WAVEISO_HD RootResult<T> templated_pipeline(const ScaledBernsteinCell<D, T>& cell,
                                            const CellSegment<T>& seg, const T& shift,
                                            const RootOptions<T>& opt) {
  Bernstein<3 * D, T> g = unscale(compose_scaled_bernstein<2>(cell, seg));
  for (int m = 0; m <= 3 * D; ++m) g[m] = g[m] - shift;
  return find_first_root_lr81(g, opt);
}

namespace dynamic {

inline constexpr int kMaxD = kMaxDegree;
inline constexpr int kMaxN = 3 * kMaxD;

// A scaled Bernstein cell of run-time degree d <= kMaxD: c[i][j][k] for i, j, k <= d.
template <class T>
struct Cell {
  T c[kMaxD + 1][kMaxD + 1][kMaxD + 1];
};

// Polynomial coefficients, the first deg + 1 used.
template <class T>
using Coeffs = T[kMaxN + 1];

// Per-axis partial sums F_k, k <= d, each of degree <= 2 kMaxD (rows padded to kMaxN + 1).
template <class T>
using AxisTerms = T[kMaxD + 1][kMaxN + 1];

// P[k] = q~^{d-k} * u~^k (compose.h, detail::basis_products).
template <class T>
WAVEISO_HD void basis_products(int d, const T& u0, const T& u1, T (&P)[kMaxD + 1][kMaxD + 1]) {
  const T q0 = T(1) - u0, q1 = T(1) - u1;
  P[0][0] = q0;
  P[0][1] = q1;
  P[1][0] = u0;
  P[1][1] = u1;
  for (int e = 1; e < d; ++e) {
    P[e + 1][e + 1] = P[e][e] * u1;
    for (int m = e; m >= 1; --m) P[e + 1][m] = P[e][m] * u0 + P[e][m - 1] * u1;
    P[e + 1][0] = P[e][0] * u0;
    for (int k = e; k >= 0; --k) {
      P[k][e + 1] = P[k][e] * q1;
      for (int m = e; m >= 1; --m) P[k][m] = P[k][m] * q0 + P[k][m - 1] * q1;
      P[k][0] = P[k][0] * q0;
    }
  }
}

// sum_k F_k * u~^k * q~^{d-k} by the recursion (compose.h, detail::axis_recursive).
template <class T>
WAVEISO_HD void axis_recursive(int d, int M, const AxisTerms<T>& F, const T& u0, const T& u1,
                               Coeffs<T>& out) {
  const T q0 = T(1) - u0, q1 = T(1) - u1;
  T up[kMaxD + 1];
  for (int m = 0; m <= M; ++m) out[m] = F[0][m];
  for (int k = 1; k <= d; ++k) {
    if (k == 1) {
      up[0] = u0;
      up[1] = u1;
    } else {
      up[k] = up[k - 1] * u1;
      for (int m = k - 1; m >= 1; --m) up[m] = up[m] * u0 + up[m - 1] * u1;
      up[0] = up[0] * u0;
    }
    out[M + k] = out[M + k - 1] * q1;
    for (int m = M + k - 1; m >= 1; --m) out[m] = out[m] * q0 + out[m - 1] * q1;
    out[0] = out[0] * q0;
    for (int a = 0; a <= M; ++a)
      for (int b = 0; b <= k; ++b) out[a + b] = out[a + b] + F[k][a] * up[b];
  }
}

// sum_k F_k * P[k] (compose.h, detail::axis_precomputed).
template <class T>
WAVEISO_HD void axis_precomputed(int d, int M, const AxisTerms<T>& F,
                                 const T (&P)[kMaxD + 1][kMaxD + 1], Coeffs<T>& out) {
  for (int k = 0; k <= d; ++k)
    for (int a = 0; a <= M; ++a)
      for (int b = 0; b <= d; ++b) {
        if (k == 0 && (a == 0 || b == d)) out[a + b] = F[k][a] * P[k][b];
        else out[a + b] = out[a + b] + F[k][a] * P[k][b];
      }
}

// SB2 (compose.h, compose_scaled_bernstein<2>): the scaled Bernstein coefficients of degree 3d.
template <class T>
WAVEISO_HD void compose_sb2(int d, const Cell<T>& cell, const CellSegment<T>& seg, Coeffs<T>& f) {
  T Pz[kMaxD + 1][kMaxD + 1], Py[kMaxD + 1][kMaxD + 1];
  basis_products(d, seg.u0[2], seg.u1[2], Pz);
  basis_products(d, seg.u0[1], seg.u1[1], Py);
  AxisTerms<T> fi;
  for (int i = 0; i <= d; ++i) {
    AxisTerms<T> fij;
    for (int j = 0; j <= d; ++j) {
      AxisTerms<T> b;
      for (int k = 0; k <= d; ++k) b[k][0] = cell.c[i][j][k];
      axis_precomputed(d, 0, b, Pz, fij[j]);
    }
    axis_precomputed(d, d, fij, Py, fi[i]);
  }
  axis_recursive(d, 2 * d, fi, seg.u0[0], seg.u1[0], f);
}

// ---- LR81 of run-time degree n, fixed iteration count (roots/lr81.h, with its certified hits, and
// its helpers in roots/root_result.h). Keep in step with lr81.h: unroll_bench checks the roots. ---

template <class T>
WAVEISO_HD bool convex_hull_rejects(int n, const Coeffs<T>& b) {
  bool pos = true, neg = true;
  for (int i = 0; i <= n; ++i) {
    pos = pos && (b[i] > T(0));
    neg = neg && (b[i] < T(0));
  }
  return pos || neg;
}

template <class T>
WAVEISO_HD bool all_finite(int n, const Coeffs<T>& b) {
  bool ok = true;
  for (int i = 0; i <= n; ++i) ok = ok && is_finite_value(b[i]);
  return ok;
}

template <class T>
WAVEISO_HD T first_polygon_crossing(int n, const Coeffs<T>& b) {
  const bool positive = b[0] > T(0);
  T t = T(1);
  bool found = false;
  for (int k = 1; k <= n; ++k) {
    if (!found && (positive ? !(b[k] > T(0)) : !(b[k] < T(0)))) {
      found = true;
      t = (T(k - 1) + b[k - 1] / (b[k - 1] - b[k])) * (T(1) / T(n));
    }
  }
  return t;
}

template <class T>
WAVEISO_HD void split(int n, const Coeffs<T>& b, const T& s, Coeffs<T>& left, Coeffs<T>& right) {
  T w[kMaxN + 1]{}; // zeroed: the compiler cannot see that n <= kMaxN
  for (int i = 0; i <= n; ++i) w[i] = b[i];
  const T q = T(1) - s;
  left[0] = w[0];
  right[n] = w[n];
  for (int r = 1; r <= n; ++r) {
    for (int i = 0; i <= n - r; ++i) w[i] = q * w[i] + s * w[i + 1];
    left[r] = w[0];
    right[n - r] = w[n - r];
  }
}

template <class T>
WAVEISO_HD void copy(int n, const Coeffs<T>& from, Coeffs<T>& to) {
  for (int i = 0; i <= n; ++i) to[i] = from[i];
}

template <class T>
WAVEISO_HD RootResult<T> lr81(int n, const Coeffs<T>& g, int iterations) {
  if (!all_finite(n, g)) return {RootStatus::kInvalid, T(0), 0};
  if (convex_hull_rejects(n, g)) return {};
  Coeffs<T> work, left, right;
  copy(n, g, work);
  T lo = T(0), hi = T(1);
  int it = 0;
  while (true) {
    if (convex_hull_rejects(n, work)) {
      if (!(hi < T(1))) return {RootStatus::kMiss, T(0), it};
      lo = hi;
      hi = T(1);
      split(n, g, lo, left, work);
      if (convex_hull_rejects(n, work)) return {RootStatus::kMiss, T(0), it};
    }
    if (work[0] == T(0)) return make_hit(lo, it);
    const T t = first_polygon_crossing(n, work);
    const bool certified = sign_of(work[n]) != sign_of(work[0]);
    const T next = lo + t * (hi - lo);
    if (!(t < T(1))) return make_hit(next, it);
    if (certified && it >= iterations) return make_hit(next, it);
    if (it >= RootOptions<T>::kMaxIterations) return make_hit(next, it);
    split(n, work, t, left, right);
    ++it;
    if (!convex_hull_rejects(n, left)) {
      copy(n, left, work);
      hi = next;
    } else {
      copy(n, right, work);
      lo = next;
    }
  }
}

// ---- the pipeline
// ---------------------------------------------------------------------------------

// As templated_pipeline, for a fixed iteration count.
template <class T>
WAVEISO_HD RootResult<T> dynamic_pipeline(int d, const Cell<T>& cell, const CellSegment<T>& seg,
                                          const T& shift, int iterations) {
  const int n = 3 * d;
  Coeffs<T> f, g;
  compose_sb2(d, cell, seg, f);
  for (int k = 0; k <= n; ++k) {
    const T b = (k == 0 || k == n) ? f[k] : f[k] * (T(1) / T(binomial(n, k)));
    g[k] = b - shift;
  }
  return lr81(n, g, iterations);
}

} // namespace dynamic
} // namespace waveiso::bench
