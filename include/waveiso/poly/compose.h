// Composition of a cell's trivariate polynomial with a ray segment (paper §3.2, eq. 3, Table 1).
//
// The segment is given by its local cell coordinates at s = 0 and s = 1 (CellSegment); along it
// the local coordinate of each axis is linear in s. The result is the univariate polynomial f(s)
// of degree 3D. Five methods, exactly those of Table 1:
//
//   naive  power form; the substitution expanded term by term, with the per-axis binomial
//          expansions (p + s·v)^i computed once.
//   PF     power form; Horner-like nested convolutions  f = sum_i r_x^i * sum_j r_y^j * sum_k a_ijk r_z^k.
//   SB0    scaled Bernstein (eq. 3); each axis by the recursion
//          c~ = b~_D u~^D + q~ * (b~_{D-1} u~^{D-1} + ... + q~ * (b~_1 u~ + b~_0 q~)).
//   SB1    as SB0, with q~^{D-k} * u~^k precomputed for the innermost axis (z).
//   SB2    as SB0, with q~^{D-k} * u~^k precomputed for the two innermost axes (z, y).
//
// As the paper notes, only one partial sum f_ij and one f_i is live at a time. Every loop bound
// depends on D only, so everything unrolls and stays in registers.
#pragma once

#include <type_traits>

#include "waveiso/core/config.h"
#include "waveiso/poly/polynomial.h"
#include "waveiso/spline/cell.h"

namespace waveiso {

// The part of a ray inside one cell: local cell coordinates (x, y, z) at s = 0 and at s = 1.
template <class T>
struct CellSegment {
  T u0[3];
  T u1[3];
};

enum class Composition { kNaive, kPF, kSB0, kSB1, kSB2 };

namespace detail {

// ---- scaled Bernstein building blocks ---------------------------------------------------------

// P[k] = q~^{D-k} * u~^k, k = 0..D: the scaled Bernstein basis polynomials of one axis composed
// with the linear map s -> u(s). Built by P_{e+1}[k] = q~ * P_e[k], P_{e+1}[e+1] = u~ * P_e[e].
template <int D, class T>
WAVEISO_HD WAVEISO_INLINE constexpr void basis_products(const T& u0, const T& u1, T (&P)[D + 1][D + 1]) {
  const T q0 = T(1) - u0, q1 = T(1) - u1;
  P[0][0] = q0;
  P[0][1] = q1;
  P[1][0] = u0;
  P[1][1] = u1;
  WAVEISO_UNROLL
  for (int e = 1; e < D; ++e) { // degree e -> e + 1
    P[e + 1][e + 1] = P[e][e] * u1;
    WAVEISO_UNROLL
    for (int m = e; m >= 1; --m) P[e + 1][m] = P[e][m] * u0 + P[e][m - 1] * u1;
    P[e + 1][0] = P[e][0] * u0;
    WAVEISO_UNROLL
    for (int k = e; k >= 0; --k) {
      P[k][e + 1] = P[k][e] * q1;
      WAVEISO_UNROLL
      for (int m = e; m >= 1; --m) P[k][m] = P[k][m] * q0 + P[k][m - 1] * q1;
      P[k][0] = P[k][0] * q0;
    }
  }
}

// up <- up · u~, from degree k - 1 to k (k = 1 starts it: up = u~): the powers u~^k of one axis
// in scaled Bernstein form, built one degree at a time.
template <int D, class T>
WAVEISO_HD WAVEISO_INLINE constexpr void next_power(int k, const T& u0, const T& u1, T (&up)[D + 1]) {
  if (k == 1) {
    up[0] = u0;
    up[1] = u1;
  } else {
    up[k] = up[k - 1] * u1;
    WAVEISO_UNROLL
    for (int m = k - 1; m >= 1; --m) up[m] = up[m] * u0 + up[m - 1] * u1;
    up[0] = up[0] * u0;
  }
}

// Sum over one axis, SB0 style: given F_k (k = 0..D) of degree M, return
// sum_k F_k * q~^{D-k} * u~^k (degree M + D) by acc_0 = F_0, acc_k = acc_{k-1} * q~ + F_k * u~^k,
// with u~^k built alongside.
template <int D, int M, class T>
WAVEISO_HD constexpr void axis_recursive(const T (&F)[D + 1][M + 1], const T& u0, const T& u1,
                                         T (&out)[M + D + 1]) {
  const T q0 = T(1) - u0, q1 = T(1) - u1;
  T up[D + 1]; // u~^k, degree k
  WAVEISO_UNROLL
  for (int m = 0; m <= M; ++m) out[m] = F[0][m];
  WAVEISO_UNROLL
  for (int k = 1; k <= D; ++k) {
    next_power<D>(k, u0, u1, up);
    // out <- out * q~ (degree M+k-1 -> M+k)
    out[M + k] = out[M + k - 1] * q1;
    WAVEISO_UNROLL
    for (int m = M + k - 1; m >= 1; --m) out[m] = out[m] * q0 + out[m - 1] * q1;
    out[0] = out[0] * q0;
    // out += F_k * u~^k
    WAVEISO_UNROLL
    for (int a = 0; a <= M; ++a) {
      WAVEISO_UNROLL
      for (int b = 0; b <= k; ++b) out[a + b] = out[a + b] + F[k][a] * up[b];
    }
  }
}

// Sum over one axis with the basis products precomputed: sum_k F_k * P[k] (degree M + D).
template <int D, int M, class T>
WAVEISO_HD constexpr void axis_precomputed(const T (&F)[D + 1][M + 1], const T (&P)[D + 1][D + 1],
                                           T (&out)[M + D + 1]) {
  WAVEISO_UNROLL
  for (int k = 0; k <= D; ++k) {
    WAVEISO_UNROLL
    for (int a = 0; a <= M; ++a) {
      WAVEISO_UNROLL
      for (int b = 0; b <= D; ++b) {
        if (k == 0 && (a == 0 || b == D)) out[a + b] = F[k][a] * P[k][b]; // first write
        else out[a + b] = out[a + b] + F[k][a] * P[k][b];
      }
    }
  }
}

// ---- power form building block ----------------------------------------------------------------

// Horner over one axis in power form: given F_k (k = 0..D) of degree M and the axis polynomial
// r(s) = p + v·s, return sum_k F_k r^k = (((F_D r + F_{D-1}) r + ...) r + F_0) (degree M + D).
// F is produced on demand by `get(k, Fk)` so that only one F_k is live.
template <int D, int M, class T, class Get>
WAVEISO_HD constexpr void axis_horner(Get get, const T& p, const T& v, T (&out)[M + D + 1]) {
  T Fk[M + 1];
  get(D, Fk);
  WAVEISO_UNROLL
  for (int m = 0; m <= M; ++m) out[m] = Fk[m];
  WAVEISO_UNROLL
  for (int k = D - 1; k >= 0; --k) {
    const int deg = M + (D - 1 - k); // degree of out before this step
    out[deg + 1] = out[deg] * v;
    WAVEISO_UNROLL
    for (int m = deg; m >= 1; --m) out[m] = out[m] * p + out[m - 1] * v;
    out[0] = out[0] * p;
    get(k, Fk);
    WAVEISO_UNROLL
    for (int m = 0; m <= M; ++m) out[m] = out[m] + Fk[m];
  }
}

} // namespace detail

// ---- the five methods -------------------------------------------------------------------------

// SB0 / SB1 / SB2: kPrecomputed (0, 1 or 2) innermost axes use precomputed basis products.
template <int kPrecomputed, int D, class T>
WAVEISO_HD constexpr ScaledBernstein<3 * D, T> compose_scaled_bernstein(
    const ScaledBernsteinCell<D, T>& cell, const CellSegment<T>& seg) {
  static_assert(kPrecomputed >= 0 && kPrecomputed <= 2);
  T Pz[D + 1][D + 1], Py[D + 1][D + 1];
  if constexpr (kPrecomputed >= 1) detail::basis_products<D>(seg.u0[2], seg.u1[2], Pz);
  if constexpr (kPrecomputed >= 2) detail::basis_products<D>(seg.u0[1], seg.u1[1], Py);

  T fi[D + 1][2 * D + 1]; // f_i for i = 0..D (consumed by the x recursion)
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    T fij[D + 1][D + 1]; // f_ij for j = 0..D
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      T b[D + 1][1];
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) b[k][0] = cell.c[i][j][k];
      if constexpr (kPrecomputed >= 1) detail::axis_precomputed<D, 0>(b, Pz, fij[j]);
      else detail::axis_recursive<D, 0>(b, seg.u0[2], seg.u1[2], fij[j]);
    }
    if constexpr (kPrecomputed >= 2) detail::axis_precomputed<D, D>(fij, Py, fi[i]);
    else detail::axis_recursive<D, D>(fij, seg.u0[1], seg.u1[1], fi[i]);
  }
  ScaledBernstein<3 * D, T> f{};
  detail::axis_recursive<D, 2 * D>(fi, seg.u0[0], seg.u1[0], f.c);
  return f;
}

// PF: nested Horner in power form.
template <int D, class T>
WAVEISO_HD constexpr Power<3 * D, T> compose_power_form(const PowerCell<D, T>& cell,
                                                        const CellSegment<T>& seg) {
  T p[3], v[3];
  WAVEISO_UNROLL
  for (int a = 0; a < 3; ++a) {
    p[a] = seg.u0[a];
    v[a] = seg.u1[a] - seg.u0[a];
  }
  Power<3 * D, T> f{};
  detail::axis_horner<D, 2 * D, T>(
      [&](int i, T (&fi)[2 * D + 1]) {
        detail::axis_horner<D, D, T>(
            [&](int j, T (&fij)[D + 1]) {
              detail::axis_horner<D, 0, T>([&](int k, T (&a)[1]) { a[0] = cell.c[i][j][k]; },
                                           p[2], v[2], fij);
            },
            p[1], v[1], fi);
      },
      p[0], v[0], f.c);
  return f;
}

// naive: expand (p + v s)^i (q + w s)^j (r + x s)^k term by term.
template <int D, class T>
WAVEISO_HD constexpr Power<3 * D, T> compose_naive(const PowerCell<D, T>& cell,
                                                   const CellSegment<T>& seg) {
  // E[a][i][e] = C(i,e) p_a^{i-e} v_a^e: the coefficient of s^e in (p_a + v_a s)^i.
  constexpr BinomialTable<D> C = binomial_table<D>();
  T E[3][D + 1][D + 1];
  WAVEISO_UNROLL
  for (int a = 0; a < 3; ++a) {
    const T p = seg.u0[a], v = seg.u1[a] - seg.u0[a];
    T pp[D + 1], vp[D + 1]; // powers p^e, v^e (index 0 unused: no multiplications by 1)
    pp[1] = p;
    vp[1] = v;
    WAVEISO_UNROLL
    for (int e = 2; e <= D; ++e) {
      pp[e] = pp[e - 1] * p;
      vp[e] = vp[e - 1] * v;
    }
    E[a][0][0] = T(1);
    WAVEISO_UNROLL
    for (int i = 1; i <= D; ++i) {
      E[a][i][0] = pp[i];
      E[a][i][i] = vp[i];
      WAVEISO_UNROLL
      for (int e = 1; e < i; ++e) E[a][i][e] = T(C(i, e)) * pp[i - e] * vp[e];
    }
  }
  Power<3 * D, T> f{};
  WAVEISO_UNROLL
  for (int m = 0; m <= 3 * D; ++m) f[m] = T(0);
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) {
        WAVEISO_UNROLL
        for (int a = 0; a <= i; ++a) {
          const T ta = (i == 0) ? cell.c[i][j][k] : T(cell.c[i][j][k] * E[0][i][a]);
          WAVEISO_UNROLL
          for (int b = 0; b <= j; ++b) {
            const T tb = (j == 0) ? ta : T(ta * E[1][j][b]);
            WAVEISO_UNROLL
            for (int c = 0; c <= k; ++c)
              f[a + b + c] = f[a + b + c] + ((k == 0) ? tb : T(tb * E[2][k][c]));
          }
        }
      }
    }
  }
  return f;
}

// ---- from a B-spline cell to the polynomial the root finders take ------------------------------

// kCellScale3<D> · f(s), where f is the cell's polynomial along the segment, in the basis that
// method C produces (Power for naive and PF, ScaledBernstein for SBx). The basis transform from
// the cell's B-spline coefficients happens here, on the fly.
template <Composition C, int D, class T>
WAVEISO_HD constexpr auto compose_cell(const BSplineCell<D, T>& cell, const CellSegment<T>& seg) {
  if constexpr (C == Composition::kNaive) return compose_naive(to_power(cell), seg);
  else if constexpr (C == Composition::kPF) return compose_power_form(to_power(cell), seg);
  else if constexpr (C == Composition::kSB0)
    return compose_scaled_bernstein<0>(to_scaled_bernstein(cell), seg);
  else if constexpr (C == Composition::kSB1)
    return compose_scaled_bernstein<1>(to_scaled_bernstein(cell), seg);
  else return compose_scaled_bernstein<2>(to_scaled_bernstein(cell), seg);
}

template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> as_bernstein(const Power<N, T>& f) { return to_bernstein(f); }
template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> as_bernstein(const ScaledBernstein<N, T>& f) { return unscale(f); }
template <int N, class T>
WAVEISO_HD constexpr Power<N, T> as_power(const Power<N, T>& f) { return f; }
template <int N, class T>
WAVEISO_HD constexpr Power<N, T> as_power(const ScaledBernstein<N, T>& f) { return to_power(unscale(f)); }

// kCellScale3<D> · (f - iso) from kCellScale3<D> · f: subtract from every coefficient
// (Bernstein partition of unity).
template <int D, int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> minus_iso(Bernstein<N, T> g, const T& iso) {
  const T shift = iso * T(kCellScale3<D>);
  WAVEISO_UNROLL
  for (int m = 0; m <= N; ++m) g[m] = g[m] - shift;
  return g;
}

// kCellScale3<D> · (f(s) - iso) in standard Bernstein form, what the Bernstein root finders take.
template <Composition C, int D, class T>
WAVEISO_HD constexpr Bernstein<3 * D, T> compose_bernstein(const BSplineCell<D, T>& cell,
                                                           const CellSegment<T>& seg, const T& iso) {
  return minus_iso<D>(as_bernstein(compose_cell<C>(cell, seg)), iso);
}

// kCellScale3<D> · (f(s) - iso) in standard Bernstein form only where the cell's Bernstein range
// holds iso, in two steps: one per cell (the basis transform and the range test), one per ray (the
// composition), so that a renderer may reuse a cell's transform across rays
// (src/cpu/transformed_cell_cache.h). The same arithmetic as compose_bernstein_if_may_contain
// below (tests/cpp/test_cell_cache.cpp checks the frames bit for bit). TransformedCell<C, D, T>
// is the basis method C composes from: the power form for naive and PF, the kCellScale3-scaled
// Bernstein form for SBx.
template <Composition C, int D, class T>
using TransformedCell = std::conditional_t<C == Composition::kNaive || C == Composition::kPF,
                                           PowerCell<D, T>, ScaledBernsteinCell<D, T>>;

// Step 1, per cell: the basis transform, and whether the cell's Bernstein range holds iso
// (spline/cell.h); t is only written when it does. For the SBx methods the range test reads the
// scaled Bernstein cell that the composition starts from, so it costs only comparisons.
template <Composition C, int D, class T>
WAVEISO_HD constexpr bool transform_if_may_contain(const BSplineCell<D, T>& cell, const T& iso,
                                                   TransformedCell<C, D, T>& t) {
  if constexpr (C == Composition::kNaive || C == Composition::kPF) {
    if (!may_contain(to_bernstein(cell), iso)) return false;
    t = to_power(cell);
  } else {
    const ScaledBernsteinCell<D, T> sb = to_scaled_bernstein(cell);
    if (!may_contain(sb, iso)) return false;
    t = sb;
  }
  return true;
}

// Step 2, per ray and cell: kCellScale3<D> · (f(s) - iso) in standard Bernstein form.
template <Composition C, int D, class T>
WAVEISO_HD constexpr Bernstein<3 * D, T> compose_transformed(const TransformedCell<C, D, T>& t,
                                                             const CellSegment<T>& seg, const T& iso) {
  if constexpr (C == Composition::kNaive) return minus_iso<D>(to_bernstein(compose_naive(t, seg)), iso);
  else if constexpr (C == Composition::kPF) return minus_iso<D>(to_bernstein(compose_power_form(t, seg)), iso);
  else {
    constexpr int kPre = (C == Composition::kSB0) ? 0 : (C == Composition::kSB1) ? 1 : 2;
    return minus_iso<D>(unscale(compose_scaled_bernstein<kPre>(t, seg)), iso);
  }
}

// kCellScale3<D> · (f(s) - iso) in standard Bernstein form, but only where the cell's Bernstein
// range holds iso (spline/cell.h): false means the cell is rejected and g is untouched. For the
// SBx methods the range test reads the scaled Bernstein cell that the composition starts from, so
// it costs only comparisons. The two steps above, written as one: in this form ptxas
// keeps the tri-cubic naive and PF render kernels free of spills, and the steps' form, tried in
// render/exact_method.h's ExactMethod, spilled 8–16 bytes there.
template <Composition C, int D, class T>
WAVEISO_HD constexpr bool compose_bernstein_if_may_contain(const BSplineCell<D, T>& cell,
                                                           const CellSegment<T>& seg, const T& iso,
                                                           Bernstein<3 * D, T>& g) {
  if constexpr (C == Composition::kNaive || C == Composition::kPF) {
    if (!may_contain(to_bernstein(cell), iso)) return false;
    g = compose_bernstein<C>(cell, seg, iso);
  } else {
    constexpr int kPre = (C == Composition::kSB0) ? 0 : (C == Composition::kSB1) ? 1 : 2;
    const ScaledBernsteinCell<D, T> sb = to_scaled_bernstein(cell);
    if (!may_contain(sb, iso)) return false;
    g = minus_iso<D>(unscale(compose_scaled_bernstein<kPre>(sb, seg)), iso);
  }
  return true;
}

// The same polynomial kCellScale3<D> · (f(s) - iso) in power form (what Sturm takes).
template <Composition C, int D, class T>
WAVEISO_HD constexpr Power<3 * D, T> compose_power(const BSplineCell<D, T>& cell,
                                                   const CellSegment<T>& seg, const T& iso) {
  Power<3 * D, T> f = as_power(compose_cell<C>(cell, seg));
  f[0] = f[0] - iso * T(kCellScale3<D>);
  return f;
}

} // namespace waveiso
