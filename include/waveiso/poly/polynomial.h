// Fixed-degree univariate polynomials in the three bases waveiso uses.
//
//   Bernstein<N, T>        p(s) = sum_k b[k] * C(N,k) (1-s)^(N-k) s^k           on s in [0, 1]
//   ScaledBernstein<N, T>  the same polynomial stored as b~[k] = C(N,k) * b[k]  (Sanchez-Reyes
//                          2003): the product of two polynomials is the plain convolution of
//                          their scaled sequences, which makes the composition of paper eq. (3)
//                          cheap.
//   Power<N, T>            p(s) = sum_k a[k] * s^k
//
// They are distinct types so that a coefficient sequence can never be read in the wrong basis.
// The degree is a template parameter: every loop over coefficients unrolls and the arrays stay in
// registers (DESIGN §3).
#pragma once

#include "waveiso/core/binomial.h"
#include "waveiso/core/config.h"

namespace waveiso {

template <int N, class T>
struct Bernstein {
  static constexpr int kDegree = N;
  T c[N + 1];
  WAVEISO_HD constexpr T& operator[](int i) { return c[i]; }
  WAVEISO_HD constexpr const T& operator[](int i) const { return c[i]; }
};

template <int N, class T>
struct ScaledBernstein {
  static constexpr int kDegree = N;
  T c[N + 1];
  WAVEISO_HD constexpr T& operator[](int i) { return c[i]; }
  WAVEISO_HD constexpr const T& operator[](int i) const { return c[i]; }
};

template <int N, class T>
struct Power {
  static constexpr int kDegree = N;
  T c[N + 1];
  WAVEISO_HD constexpr T& operator[](int i) { return c[i]; }
  WAVEISO_HD constexpr const T& operator[](int i) const { return c[i]; }
};

// ---- convolution: the product of two scaled-Bernstein (or two power-form) sequences ----------

namespace detail {
template <int N, int M, class T>
WAVEISO_HD constexpr void convolve_into(const T* a, const T* b, T* r) {
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) {
    WAVEISO_UNROLL
    for (int j = 0; j <= M; ++j) {
      // (i == 0 || j == M) is the first visit of r[i+j] in this loop order: assign, don't add 0.
      if (i == 0 || j == M) r[i + j] = a[i] * b[j];
      else r[i + j] = r[i + j] + a[i] * b[j];
    }
  }
}
} // namespace detail

template <int N, int M, class T>
WAVEISO_HD constexpr ScaledBernstein<N + M, T> convolve(const ScaledBernstein<N, T>& a,
                                                        const ScaledBernstein<M, T>& b) {
  ScaledBernstein<N + M, T> r{};
  detail::convolve_into<N, M>(a.c, b.c, r.c);
  return r;
}

template <int N, int M, class T>
WAVEISO_HD constexpr Power<N + M, T> convolve(const Power<N, T>& a, const Power<M, T>& b) {
  Power<N + M, T> r{};
  detail::convolve_into<N, M>(a.c, b.c, r.c);
  return r;
}

// ---- basis changes ----------------------------------------------------------------------------

template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> unscale(const ScaledBernstein<N, T>& p) {
  constexpr BinomialTable<N> C = binomial_table<N>();
  Bernstein<N, T> b{};
  WAVEISO_UNROLL
  for (int k = 0; k <= N; ++k) {
    if (k == 0 || k == N) b[k] = p[k]; // C(N,0) = C(N,N) = 1: no multiplication at the ends
    else b[k] = p[k] * (T(1) / T(C(N, k)));
  }
  return b;
}

template <int N, class T>
WAVEISO_HD constexpr ScaledBernstein<N, T> scale(const Bernstein<N, T>& b) {
  constexpr BinomialTable<N> C = binomial_table<N>();
  ScaledBernstein<N, T> p{};
  WAVEISO_UNROLL
  for (int k = 0; k <= N; ++k) p[k] = (k == 0 || k == N) ? b[k] : T(b[k] * T(C(N, k)));
  return p;
}

// Power form to Bernstein form on [0, 1]:  b_k = sum_{i<=k} C(k,i)/C(N,i) a_i.
template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> to_bernstein(const Power<N, T>& a) {
  constexpr BinomialTable<N> C = binomial_table<N>();
  Bernstein<N, T> b{};
  WAVEISO_UNROLL
  for (int k = 0; k <= N; ++k) {
    T s = a[0];
    WAVEISO_UNROLL
    for (int i = 1; i <= k; ++i) s = s + a[i] * (T(C(k, i)) / T(C(N, i)));
    b[k] = s;
  }
  return b;
}

// Bernstein form on [0, 1] to power form:  a_i = C(N,i) sum_{k<=i} (-1)^(i-k) C(i,k) b_k.
template <int N, class T>
WAVEISO_HD constexpr Power<N, T> to_power(const Bernstein<N, T>& b) {
  constexpr BinomialTable<N> C = binomial_table<N>();
  Power<N, T> a{};
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) {
    T s = b[i];
    WAVEISO_UNROLL
    for (int k = 0; k < i; ++k) {
      const T w = T(C(i, k));
      if ((i - k) % 2 == 0) s = s + w * b[k];
      else s = s - w * b[k];
    }
    a[i] = s * T(C(N, i));
  }
  return a;
}

// ---- evaluation -------------------------------------------------------------------------------

// de Casteljau: numerically the most stable way to evaluate a Bernstein polynomial.
template <int N, class T>
WAVEISO_HD constexpr T evaluate(const Bernstein<N, T>& b, const T& s) {
  T w[N + 1];
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) w[i] = b[i];
  const T q = T(1) - s;
  WAVEISO_UNROLL
  for (int r = 1; r <= N; ++r) {
    WAVEISO_UNROLL
    for (int i = 0; i <= N - r; ++i) w[i] = q * w[i] + s * w[i + 1];
  }
  return w[0];
}

template <int N, class T>
WAVEISO_HD constexpr T evaluate(const Power<N, T>& a, const T& s) {
  T r = a[N];
  WAVEISO_UNROLL
  for (int i = N - 1; i >= 0; --i) r = r * s + a[i];
  return r;
}

// Value and derivative d/ds of a Bernstein polynomial (the last de Casteljau step gives both).
template <class T>
struct ValueAndDerivative {
  T value, derivative;
};

template <int N, class T>
WAVEISO_HD constexpr ValueAndDerivative<T> evaluate_with_derivative(const Bernstein<N, T>& b,
                                                                       const T& s) {
  if constexpr (N == 0) {
    return {b[0], T(0)};
  } else {
    T w[N + 1];
    WAVEISO_UNROLL
    for (int i = 0; i <= N; ++i) w[i] = b[i];
    const T q = T(1) - s;
    WAVEISO_UNROLL
    for (int r = 1; r < N; ++r) {
      WAVEISO_UNROLL
      for (int i = 0; i <= N - r; ++i) w[i] = q * w[i] + s * w[i + 1];
    }
    return {q * w[0] + s * w[1], T(N) * (w[1] - w[0])};
  }
}

// ---- subdivision ------------------------------------------------------------------------------

// de Casteljau split at s: `left` is the polynomial on [0, s], `right` on [s, 1], each
// reparametrised to [0, 1].
template <int N, class T>
WAVEISO_HD constexpr void split(const Bernstein<N, T>& b, const T& s, Bernstein<N, T>& left,
                                Bernstein<N, T>& right) {
  T w[N + 1];
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) w[i] = b[i];
  const T q = T(1) - s;
  left[0] = w[0];
  right[N] = w[N];
  WAVEISO_UNROLL
  for (int r = 1; r <= N; ++r) {
    WAVEISO_UNROLL
    for (int i = 0; i <= N - r; ++i) w[i] = q * w[i] + s * w[i + 1];
    left[r] = w[0];
    right[N - r] = w[N - r];
  }
}

// The polynomial restricted to [s, 1], reparametrised to [0, 1] (right half of a split).
template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> restrict_right(const Bernstein<N, T>& b, const T& s) {
  Bernstein<N, T> left{}, right{};
  split(b, s, left, right);
  return right;
}

// g restricted to [a, b] (0 <= a <= b <= 1) and reparametrised to [0, 1]: de Casteljau at b
// keeping the left part, then at a/b keeping the right part, in place (d(d+1)/2 lerps each).
template <int N, class T>
WAVEISO_HD constexpr Bernstein<N, T> restrict_to(const Bernstein<N, T>& g, T a, T b) {
  T w[N + 1], left[N + 1];
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) w[i] = g[i];
  if (b < T(1)) {
    const T q = T(1) - b;
    left[0] = w[0];
    WAVEISO_UNROLL
    for (int r = 1; r <= N; ++r) {
      WAVEISO_UNROLL
      for (int i = 0; i <= N - r; ++i) w[i] = q * w[i] + b * w[i + 1];
      left[r] = w[0];
    }
    WAVEISO_UNROLL
    for (int i = 0; i <= N; ++i) w[i] = left[i];
  }
  Bernstein<N, T> out{};
  if (a > T(0) && b > T(0)) {
    const T t = a / b, q = T(1) - t;
    out[N] = w[N];
    WAVEISO_UNROLL
    for (int r = 1; r <= N; ++r) {
      WAVEISO_UNROLL
      for (int i = 0; i <= N - r; ++i) w[i] = q * w[i] + t * w[i + 1];
      out[N - r] = w[N - r];
    }
  } else {
    WAVEISO_UNROLL
    for (int i = 0; i <= N; ++i) out[i] = w[i];
  }
  return out;
}

} // namespace waveiso
