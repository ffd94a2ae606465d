// One cell of the tensor-product B-spline and its polynomial (DESIGN §1, §2; paper §3.4).
//
// A cell's trivariate polynomial is defined by the (D+1)^3 B-spline coefficients around it. It is
// stored as a Trivariate block c[i][j][k], i along x, j along y, k along z, tagged with its
// basis so that a block can never be read in the wrong one. No per-cell polynomial is stored in
// a scene: the basis transform below runs on the fly, 3·(D+1)^2 one-dimensional transforms.
//
// Which cell and which coefficients (DESIGN §1): for odd D the cell of x is [i, i+1] with
// i = floor(x); for even D it is [i-1/2, i+1/2] with i = floor(x + 1/2). Either way the cell needs
// the coefficients first..first+D with first = i - D/2 (integer division), and its local
// coordinate is u = x - i + (D even ? 1/2 : 0) in [0, 1].
#pragma once

#include "waveiso/core/config.h"
#include "waveiso/poly/polynomial.h"

namespace waveiso {

enum class Basis { kBSpline, kBernstein, kScaledBernstein, kPower };

template <Basis B, int D, class T>
struct Trivariate {
  static_assert(kSupportedDegree<D>, "waveiso supports B-spline degrees 1, 2 and 3");
  static constexpr Basis kBasis = B;
  static constexpr int kDegree = D;
  T c[D + 1][D + 1][D + 1]; // [x][y][z]
};

template <int D, class T> using BSplineCell = Trivariate<Basis::kBSpline, D, T>;
template <int D, class T> using BernsteinCell = Trivariate<Basis::kBernstein, D, T>;
template <int D, class T> using ScaledBernsteinCell = Trivariate<Basis::kScaledBernstein, D, T>;
template <int D, class T> using PowerCell = Trivariate<Basis::kPower, D, T>;

// ---- cell location ----------------------------------------------------------------------------

// Offset of a cell's local coordinate: u = x - i + kCellShift<D>.
template <int D>
inline constexpr double kCellShift = (D % 2 == 0) ? 0.5 : 0.0;

// First coefficient index a cell needs, relative to its cell index i.
template <int D>
inline constexpr int kFirstCoefficientOffset = -(D / 2);

// ---- 1-D basis transforms ---------------------------------------------------------------------
//
// The "fast" transforms compute kCellScale<D> times the result so that the matrices hold small
// integers (paper §3.4: "the matrices can be scaled with a constant factor, thus reducing the
// number of required operations"). Over three axes the factor is kCellScale<D>^3; it is folded
// into the isovalue, never divided out per cell.

template <int D>
inline constexpr int kCellScale = (D == 1) ? 1 : (D == 2) ? 2 : 6;

template <int D>
inline constexpr int kCellScale3 = kCellScale<D> * kCellScale<D> * kCellScale<D>;

// B-spline coefficients c[0..D] of a cell -> kCellScale<D> * scaled Bernstein coefficients
// C(D,k)·b_k. With b from DESIGN §2:
//   D=1: [c0, c1]
//   D=2: 2·[b0, 2·b1, b2]     = [c0+c1, 4c1, c1+c2]
//   D=3: 6·[b0, 3b1, 3b2, b3] = [c0+4c1+c2, 6(c1+s), 6(c2+s), c1+4c2+c3] with s = c1+c2
template <int D, class T>
WAVEISO_HD constexpr void bspline_to_scaled_bernstein_1d(const T (&c)[D + 1], T (&out)[D + 1]) {
  if constexpr (D == 1) {
    out[0] = c[0];
    out[1] = c[1];
  } else if constexpr (D == 2) {
    out[0] = c[0] + c[1];
    out[1] = T(4) * c[1];
    out[2] = c[1] + c[2];
  } else {
    const T s = c[1] + c[2];
    out[0] = (c[0] + c[2]) + T(4) * c[1];
    out[1] = T(6) * (c[1] + s);
    out[2] = T(6) * (c[2] + s);
    out[3] = (c[1] + c[3]) + T(4) * c[2];
  }
}

// B-spline coefficients -> kCellScale<D> * power-form coefficients a_k of the cell polynomial
// in its local coordinate u:
//   D=1: [c0, c1-c0]
//   D=2: [c0+c1, 2(c1-c0), c0-2c1+c2]
//   D=3: [c0+4c1+c2, 3(c2-c0), 3(c0+c2-2c1), (c3-c0)+3(c1-c2)]
template <int D, class T>
WAVEISO_HD constexpr void bspline_to_power_1d(const T (&c)[D + 1], T (&out)[D + 1]) {
  if constexpr (D == 1) {
    out[0] = c[0];
    out[1] = c[1] - c[0];
  } else if constexpr (D == 2) {
    out[0] = c[0] + c[1];
    out[1] = T(2) * (c[1] - c[0]);
    out[2] = (c[0] + c[2]) - T(2) * c[1];
  } else {
    const T e = c[0] + c[2];
    out[0] = e + T(4) * c[1];
    out[1] = T(3) * (c[2] - c[0]);
    out[2] = T(3) * (e - T(2) * c[1]);
    out[3] = (c[3] - c[0]) + T(3) * (c[1] - c[2]);
  }
}

// B-spline coefficients -> standard Bernstein coefficients b_k (exact, no scale): DESIGN §2.
template <int D, class T>
WAVEISO_HD constexpr void bspline_to_bernstein_1d(const T (&c)[D + 1], T (&out)[D + 1]) {
  T s[D + 1];
  bspline_to_scaled_bernstein_1d<D>(c, s);
  constexpr BinomialTable<D> C = binomial_table<D>();
  const T inv_scale = T(1) / T(kCellScale<D>);
  WAVEISO_UNROLL
  for (int k = 0; k <= D; ++k) out[k] = s[k] * (inv_scale / T(C(D, k)));
}

// ---- 3-D (tensor-product) transforms ----------------------------------------------------------

namespace detail {
// Apply a 1-D transform along z, then y, then x: 3·(D+1)^2 one-dimensional transforms.
template <int D, class T, class F>
WAVEISO_HD constexpr void separable(const T (&in)[D + 1][D + 1][D + 1],
                                    T (&out)[D + 1][D + 1][D + 1], F transform) {
  T line[D + 1], res[D + 1];
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) transform(in[i][j], out[i][j]); // along z
  }
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    WAVEISO_UNROLL
    for (int k = 0; k <= D; ++k) { // along y
      WAVEISO_UNROLL
      for (int j = 0; j <= D; ++j) line[j] = out[i][j][k];
      transform(line, res);
      WAVEISO_UNROLL
      for (int j = 0; j <= D; ++j) out[i][j][k] = res[j];
    }
  }
  WAVEISO_UNROLL
  for (int j = 0; j <= D; ++j) {
    WAVEISO_UNROLL
    for (int k = 0; k <= D; ++k) { // along x
      WAVEISO_UNROLL
      for (int i = 0; i <= D; ++i) line[i] = out[i][j][k];
      transform(line, res);
      WAVEISO_UNROLL
      for (int i = 0; i <= D; ++i) out[i][j][k] = res[i];
    }
  }
}
} // namespace detail

// kCellScale3<D> times the cell polynomial, in scaled Bernstein form.
template <int D, class T>
WAVEISO_HD constexpr ScaledBernsteinCell<D, T> to_scaled_bernstein(const BSplineCell<D, T>& cell) {
  ScaledBernsteinCell<D, T> r{};
  detail::separable<D, T>(cell.c, r.c, [](const T (&a)[D + 1], T (&b)[D + 1]) {
    bspline_to_scaled_bernstein_1d<D, T>(a, b);
  });
  return r;
}

// kCellScale3<D> times the cell polynomial, in power form.
template <int D, class T>
WAVEISO_HD constexpr PowerCell<D, T> to_power(const BSplineCell<D, T>& cell) {
  PowerCell<D, T> r{};
  detail::separable<D, T>(cell.c, r.c,
                          [](const T (&a)[D + 1], T (&b)[D + 1]) { bspline_to_power_1d<D, T>(a, b); });
  return r;
}

// The cell polynomial itself (no scale), in standard Bernstein form.
template <int D, class T>
WAVEISO_HD constexpr BernsteinCell<D, T> to_bernstein(const BSplineCell<D, T>& cell) {
  BernsteinCell<D, T> r{};
  detail::separable<D, T>(cell.c, r.c, [](const T (&a)[D + 1], T (&b)[D + 1]) {
    bspline_to_bernstein_1d<D, T>(a, b);
  });
  return r;
}

// ---- convex hull tests --------------------------------------------------------------------------
//
// A cell's polynomial lies within the range of its coefficients in the B-spline basis and in the
// Bernstein basis (both partitions of unity with non-negative functions). The Bernstein range is
// the tighter one: on real data it rejects about two thirds of the cells that the B-spline range
// passes (bench/render_bench, Bucky at iso 51: 0.74 instead of 2.37 cells per ray), so renderers
// test it before composing.

namespace detail {
template <int D, class T, class Threshold>
WAVEISO_HD WAVEISO_INLINE constexpr bool range_contains(const T (&c)[D + 1][D + 1][D + 1], Threshold threshold) {
  bool below = false, above = false;
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) {
        const T t = threshold(i, j, k);
        below = below || !(c[i][j][k] > t);
        above = above || !(c[i][j][k] < t);
      }
    }
  }
  return below && above;
}
} // namespace detail

template <int D, class T>
WAVEISO_HD constexpr bool may_contain(const BSplineCell<D, T>& cell, const T& iso) {
  return detail::range_contains<D, T>(cell.c, [&](int, int, int) { return iso; });
}

template <int D, class T>
WAVEISO_HD constexpr bool may_contain(const BernsteinCell<D, T>& cell, const T& iso) {
  return detail::range_contains<D, T>(cell.c, [&](int, int, int) { return iso; });
}

// For the kCellScale3-scaled form that to_scaled_bernstein returns: b~_ijk is
// kCellScale3 · C(D,i) C(D,j) C(D,k) · b_ijk, so each coefficient meets its own threshold.
template <int D, class T>
WAVEISO_HD constexpr bool may_contain(const ScaledBernsteinCell<D, T>& cell, const T& iso) {
  constexpr BinomialTable<D> C = binomial_table<D>();
  const T s = iso * T(kCellScale3<D>);
  return detail::range_contains<D, T>(cell.c, [&](int i, int j, int k) {
    return s * T(C(D, i) * C(D, j) * C(D, k));
  });
}

// ---- evaluation and gradient ------------------------------------------------------------------

// The value alone, straight from the B-spline basis: the D+1 weights of each axis, then
// (D+1)^3 multiply-adds. Cheaper than a basis transform when a cell is evaluated once or twice
// (the sampling method).
template <int D, class T>
WAVEISO_HD constexpr void bspline_weights(const T& u, T (&w)[D + 1]) {
  const T q = T(1) - u;
  if constexpr (D == 1) {
    w[0] = q;
    w[1] = u;
  } else if constexpr (D == 2) {
    w[0] = T(0.5) * q * q;
    w[2] = T(0.5) * u * u;
    w[1] = T(1) - w[0] - w[2];
  } else {
    const T u2 = u * u, u3 = u2 * u;
    w[0] = q * q * q * (T(1) / T(6));
    w[3] = u3 * (T(1) / T(6));
    w[1] = (T(3) * u3 - T(6) * u2 + T(4)) * (T(1) / T(6));
    w[2] = T(1) - w[0] - w[1] - w[3];
  }
}

template <int D, class T>
WAVEISO_HD constexpr T evaluate(const BSplineCell<D, T>& cell, const T& u, const T& v, const T& w) {
  T wu[D + 1], wv[D + 1], ww[D + 1];
  bspline_weights<D>(u, wu);
  bspline_weights<D>(v, wv);
  bspline_weights<D>(w, ww);
  T sum = T(0);
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    T si = T(0);
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      T sj = T(0);
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) sj = sj + cell.c[i][j][k] * ww[k];
      si = si + sj * wv[j];
    }
    sum = sum + si * wu[i];
  }
  return sum;
}

template <class T>
struct ValueAndGradient {
  T value;
  T gradient[3]; // d/du, d/dv, d/dw in the cell's local coordinates (= index-space units)
};

// The B-spline weights and their derivatives d/du.
template <int D, class T>
WAVEISO_HD constexpr void bspline_weights_and_derivatives(const T& u, T (&w)[D + 1], T (&dw)[D + 1]) {
  bspline_weights<D>(u, w);
  const T q = T(1) - u;
  if constexpr (D == 1) {
    dw[0] = T(-1);
    dw[1] = T(1);
  } else if constexpr (D == 2) {
    dw[0] = -q;
    dw[2] = u;
    dw[1] = q - u;
  } else {
    dw[0] = T(-0.5) * q * q;
    dw[3] = T(0.5) * u * u;
    dw[1] = (T(1.5) * u - T(2)) * u;
    dw[2] = T(0) - dw[0] - dw[1] - dw[3];
  }
}

// Value and analytic gradient straight from the B-spline basis: the weights and their
// derivatives per axis, then two (D+1)^3 contractions along z and smaller ones along y and x.
// For one point per cell (a hit's normal) this is cheaper than a basis transform followed by
// de Casteljau below: 192 multiply-adds against about 600 for D = 3.
template <int D, class T>
WAVEISO_HD constexpr ValueAndGradient<T> evaluate_with_gradient(const BSplineCell<D, T>& cell, const T& u,
                                                                const T& v, const T& w) {
  T wu[D + 1], du[D + 1], wv[D + 1], dv[D + 1], ww[D + 1], dw[D + 1];
  bspline_weights_and_derivatives<D>(u, wu, du);
  bspline_weights_and_derivatives<D>(v, wv, dv);
  bspline_weights_and_derivatives<D>(w, ww, dw);
  ValueAndGradient<T> r{T(0), {T(0), T(0), T(0)}};
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    T s = T(0), s_v = T(0), s_w = T(0); // along j: value, d/dv, d/dw
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      T z = T(0), z_w = T(0); // along k: value, d/dw
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) {
        z = z + cell.c[i][j][k] * ww[k];
        z_w = z_w + cell.c[i][j][k] * dw[k];
      }
      s = s + z * wv[j];
      s_v = s_v + z * dv[j];
      s_w = s_w + z_w * wv[j];
    }
    r.value = r.value + s * wu[i];
    r.gradient[0] = r.gradient[0] + s * du[i];
    r.gradient[1] = r.gradient[1] + s_v * wu[i];
    r.gradient[2] = r.gradient[2] + s_w * wu[i];
  }
  return r;
}

// Value and analytic gradient of a cell polynomial at local coordinates (u, v, w), by tensor
// de Casteljau: reduce along z, then y, then x, carrying derivatives. Used for normals: never a
// central difference of samples (DESIGN §4).
template <int D, class T>
WAVEISO_HD constexpr ValueAndGradient<T> evaluate_with_gradient(const BernsteinCell<D, T>& cell,
                                                                const T& u, const T& v,
                                                                const T& w) {
  Bernstein<D, T> line{};
  Bernstein<D, T> fz[D + 1], fzw[D + 1]; // per i: along j, value and d/dw
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      WAVEISO_UNROLL
      for (int k = 0; k <= D; ++k) line[k] = cell.c[i][j][k];
      const auto r = evaluate_with_derivative(line, w);
      fz[i][j] = r.value;
      fzw[i][j] = r.derivative;
    }
  }
  Bernstein<D, T> gx{}, gxv{}, gxw{}; // along i: value, d/dv, d/dw
  WAVEISO_UNROLL
  for (int i = 0; i <= D; ++i) {
    const auto r = evaluate_with_derivative(fz[i], v);
    gx[i] = r.value;
    gxv[i] = r.derivative;
    gxw[i] = evaluate(fzw[i], v);
  }
  const auto r = evaluate_with_derivative(gx, u);
  return {r.value, {r.derivative, evaluate(gxv, u), evaluate(gxw, u)}};
}

} // namespace waveiso
