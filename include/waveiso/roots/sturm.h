// Sturm: power-form root finder (paper §3.3, after [LS75]).
//
// The Sturm sequence S_0 = p, S_1 = p', S_{k+1} = -(S_{k-1} mod S_k) is computed once; the number
// of distinct roots in (a, b] is V(a) - V(b), V(x) the sign changes of (S_k(x)). Bisection keeps
// the half holding the first root. Memory is the whole sequence, (N+1)^2 coefficients (of which
// (N+1)(N+2)/2 are used), and power form loses accuracy as N grows: both as the paper reports.
// Unlike the sign-change finders it also finds roots of even multiplicity. One iteration = one
// bisection step; the error estimate is the bracket width.
//
// Precision: the sequence is computed in Acc, by default double for float input. In float the
// power-form sequence of a degree-9 cell polynomial loses the first root outright (seen as holes
// in rendered spheres); Acc = float reproduces the paper's all-float variant for Table 2.
//
// Degrees are tracked at run time: a leading coefficient below 64 epsilons of the largest one of
// its polynomial counts as zero (exact zero for exact arithmetic, whose epsilon is 0).
#pragma once

#include <limits>
#include <type_traits>

#include "waveiso/roots/root_result.h"

namespace waveiso {

template <int N, class T>
struct SturmSequence {
  T s[N + 1][N + 1]; // s[k][0..deg[k]]
  int deg[N + 1];
  int count = 0; // number of polynomials in the sequence

  // Sign changes of (S_k(x)), zeros skipped.
  WAVEISO_HD constexpr int sign_changes_at(const T& x) const {
    int changes = 0, last = 0;
    for (int k = 0; k < count; ++k) {
      T v = s[k][deg[k]];
      for (int i = deg[k] - 1; i >= 0; --i) v = v * x + s[k][i];
      const int sg = sign_of(v);
      if (sg != 0) {
        if (last != 0 && sg != last) ++changes;
        last = sg;
      }
    }
    return changes;
  }
};

namespace detail {
// Divide by the largest magnitude (a positive factor: signs, hence counts, are unchanged) and
// drop negligible leading coefficients. Returns the degree, -1 for the zero polynomial.
template <int N, class T>
WAVEISO_HD constexpr int rescale_and_trim(T (&a)[N + 1], int deg) {
  T big = T(0);
  for (int i = 0; i <= deg; ++i) if (abs_value(a[i]) > big) big = abs_value(a[i]);
  if (!(big > T(0))) return -1;
  for (int i = 0; i <= deg; ++i) a[i] = a[i] / big;
  const T negligible = T(64) * std::numeric_limits<T>::epsilon();
  while (deg > 0 && !(abs_value(a[deg]) > negligible)) --deg;
  return deg;
}
} // namespace detail

template <int N, class T>
WAVEISO_HD constexpr SturmSequence<N, T> make_sturm_sequence(const Power<N, T>& p) {
  SturmSequence<N, T> q{};
  for (int i = 0; i <= N; ++i) q.s[0][i] = p[i];
  q.deg[0] = detail::rescale_and_trim<N>(q.s[0], N);
  if (q.deg[0] < 0) return q; // zero polynomial: empty sequence
  q.count = 1;
  if (q.deg[0] == 0) return q;
  for (int i = 1; i <= q.deg[0]; ++i) q.s[1][i - 1] = T(i) * q.s[0][i];
  q.deg[1] = detail::rescale_and_trim<N>(q.s[1], q.deg[0] - 1);
  q.count = 2;
  while (q.count <= N && q.deg[q.count - 1] > 0) {
    const int k = q.count;
    // r = S_{k-2} mod S_{k-1}, by long division (remainder kept in place of a copy of S_{k-2})
    T r[N + 1];
    int dr = q.deg[k - 2];
    for (int i = 0; i <= dr; ++i) r[i] = q.s[k - 2][i];
    const int db = q.deg[k - 1];
    for (int top = dr; top >= db; --top) {
      const T f = r[top] / q.s[k - 1][db];
      for (int i = 0; i <= db; ++i) r[top - db + i] = r[top - db + i] - f * q.s[k - 1][i];
    }
    dr = db - 1;
    for (int i = 0; i <= dr; ++i) q.s[k][i] = -r[i];
    const int d = detail::rescale_and_trim<N>(q.s[k], dr);
    if (d < 0) break; // zero remainder: S_{k-1} is gcd(p, p') (multiple roots); sequence ends
    q.deg[k] = d;
    q.count = k + 1;
  }
  return q;
}

template <class T>
using SturmAccumulator = std::conditional_t<std::is_same_v<T, float>, double, T>;

namespace detail {
// The finder proper, on the power form already in the accumulation type.
template <int N, class T, class Acc>
WAVEISO_HD constexpr RootResult<T> sturm_bisection(const Power<N, Acc>& p, const RootOptions<T>& opt) {
  if (p[0] == Acc(0)) return make_hit(T(0), 0); // root at the start (also g ≡ 0)
  const SturmSequence<N, Acc> seq = make_sturm_sequence(p);
  if (seq.count == 0) return make_hit(T(0), 0);
  Acc lo = Acc(0), hi = Acc(1);
  int v_lo = seq.sign_changes_at(lo);
  if (v_lo - seq.sign_changes_at(hi) <= 0) return {};
  const int budget = opt.budget();
  int it = 0;
  for (; it < budget && !opt.converged(T(hi - lo)); ++it) {
    const Acc mid = lo + (hi - lo) * Acc(0.5);
    const int v_mid = seq.sign_changes_at(mid);
    if (v_lo - v_mid > 0) {
      hi = mid;
    } else {
      lo = mid;
      v_lo = v_mid;
    }
  }
  return make_hit(T(lo + (hi - lo) * Acc(0.5)), it);
}

template <int N, class Acc, template <int, class> class Poly, class T>
WAVEISO_HD constexpr Poly<N, Acc> widen(const Poly<N, T>& p) {
  Poly<N, Acc> r{};
  for (int i = 0; i <= N; ++i) r[i] = Acc(p[i]);
  return r;
}
} // namespace detail

template <int N, class T, class Acc = SturmAccumulator<T>>
WAVEISO_HD constexpr RootResult<T> find_first_root_sturm(const Power<N, T>& p,
                                                         const RootOptions<T>& opt = {}) {
  if (!all_finite(p)) return {RootStatus::kInvalid, T(0), 0};
  return detail::sturm_bisection<N, T, Acc>(detail::widen<N, Acc>(p), opt);
}

// Bernstein input: the convex-hull reject first, then the power form (converted in Acc).
template <int N, class T, class Acc = SturmAccumulator<T>>
WAVEISO_HD constexpr RootResult<T> find_first_root_sturm(const Bernstein<N, T>& g,
                                                         const RootOptions<T>& opt = {}) {
  if (!all_finite(g)) return {RootStatus::kInvalid, T(0), 0};
  if (convex_hull_rejects(g)) return {};
  return detail::sturm_bisection<N, T, Acc>(to_power(detail::widen<N, Acc>(g)), opt);
}

} // namespace waveiso
