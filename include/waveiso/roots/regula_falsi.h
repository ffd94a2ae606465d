// RF: isolate the first root by de Casteljau bisection, then refine it by regula falsi
// safeguarded with bisection (paper §3.3, Table 2).
//
// Isolation: a piece whose control polygon has no sign change is root-free and skipped; exactly
// one sign change (Descartes' rule for Bernstein form) means exactly one simple root, and the
// piece brackets it; more means split at 1/2 and look at the left half first. As in LR81 the
// unexamined pieces always form [hi, 1]. Isolation stops after kMaxIsolationSplits splits (a cluster
// of roots, or a tangential contact, that bisection cannot separate): the first polygon
// crossing of the current piece is reported.
// Refinement: Illinois-style regula falsi on the isolated piece, with a bisection step whenever a
// step failed to halve the bracket, so the bracket shrinks at least geometrically. One
// iteration = one refinement step; the error estimate is the bracket width.
#pragma once

#include "waveiso/roots/root_result.h"

namespace waveiso {

template <int N, class T>
WAVEISO_HD constexpr RootResult<T> find_first_root_regula_falsi(const Bernstein<N, T>& g,
                                                                const RootOptions<T>& opt = {}) {
  constexpr int kMaxIsolationSplits = 48; // over all pieces: bounds the work whatever g is
  if (!all_finite(g)) return {RootStatus::kInvalid, T(0), 0};
  if (convex_hull_rejects(g)) return {};
  Bernstein<N, T> work = g, left{}, right{};
  T lo = T(0), hi = T(1);
  // ---- isolation ----
  for (int splits = 0;; ++splits) {
    if (work[0] == T(0)) return make_hit(lo, 0);
    const int changes = sign_changes(work);
    if (changes == 0) {
      if (work[N] == T(0)) return make_hit(hi, 0);
      if (!(hi < T(1))) return {}; // root-free up to 1
      lo = hi;                     // root-free: continue on [hi, 1]
      hi = T(1);
      work = restrict_right(g, lo);
      continue;
    }
    if (changes == 1 && work[N] != T(0)) break; // isolated: work(0), work(1) differ in sign
    if (splits >= kMaxIsolationSplits) return make_hit(lo + first_polygon_crossing(work) * (hi - lo), 0);
    split(work, T(0.5), left, right);
    const T mid = lo + (hi - lo) * T(0.5);
    if (sign_changes(left) > 0 || left[N] == T(0)) {
      work = left;
      hi = mid;
    } else {
      work = right;
      lo = mid;
    }
  }
  // ---- refinement on the local parameter of `work`: work(a) and work(b) differ in sign ----
  T a = T(0), b = T(1), fa = work[0], fb = work[N];
  int side = 0; // Illinois: which end was kept last time (-1 a, +1 b)
  const int budget = opt.budget();
  int it = 0;
  for (; it < budget && !opt.converged((b - a) * (hi - lo)); ++it) {
    const T width = b - a;
    T x = a + fa * (b - a) / (fa - fb);
    if (!(x > a && x < b)) x = a + (b - a) * T(0.5); // rounding pushed it out: bisect
    const T fx = evaluate(work, x);
    if (fx == T(0)) return make_hit(lo + x * (hi - lo), it + 1);
    if ((fx > T(0)) == (fa > T(0))) {
      a = x;
      fa = fx;
      if (side == -1) fb = fb * T(0.5);
      side = -1;
    } else {
      b = x;
      fb = fx;
      if (side == +1) fa = fa * T(0.5);
      side = +1;
    }
    if (b - a > width * T(0.5)) { // too slow: one bisection step
      const T m = a + (b - a) * T(0.5);
      const T fm = evaluate(work, m);
      if (fm == T(0)) return make_hit(lo + m * (hi - lo), it + 1);
      if ((fm > T(0)) == (fa > T(0))) {
        a = m;
        fa = fm;
      } else {
        b = m;
        fb = fm;
      }
      side = 0;
    }
  }
  const T mid = a + (b - a) * T(0.5);
  const T x = (fa == fb) ? mid : T(a + fa * (b - a) / (fa - fb));
  const T xc = (x > a && x < b) ? x : mid;
  return make_hit(lo + xc * (hi - lo), it);
}

} // namespace waveiso
