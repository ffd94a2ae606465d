// [LR81] Lane & Riesenfeld, "Bounds on a polynomial", BIT 21 (1981).
//
// Subdivide the Bernstein control polygon with de Casteljau at its first crossing of zero and
// keep the left part if it can hold a root, else the right part. Constant memory, no indexed
// storage: the paper's recommended finder (Table 2). One iteration = one split.
//
// First-root bookkeeping without a stack: the pieces not yet examined always form [hi, 1] (a
// step keeps the left part, or the right one only when the left holds no root, which leaves
// nothing before it unexamined), so when the current piece turns out to be root-free we
// restart on [hi, 1], cut from the original polynomial by one more de Casteljau split.
// Error estimate for the tolerance mode: the change of the root estimate between iterations
// (LR81 converges quadratically, so the change bounds the error well).
//
// Certified hits (beyond the paper): the iteration budget sets the accuracy, but a hit is only
// reported once the current piece [lo, hi] brackets a sign change (g(lo), g(hi) of opposite
// sign); since [0, lo) is root-free, that bracket holds the first root. Until then subdivision
// goes on, up to RootOptions::kMaxIterations, so a polygon that merely dips below zero without the
// polynomial doing so is not reported as a surface with a fixed budget of 3. Only a tangential
// contact (no sign change at all) uses up the cap and is reported at the contact.
#pragma once

#include "waveiso/roots/root_result.h"

namespace waveiso {

template <int N, class T>
WAVEISO_HD constexpr RootResult<T> find_first_root_lr81(const Bernstein<N, T>& g,
                                                        const RootOptions<T>& opt = {}) {
  if (!all_finite(g)) return {RootStatus::kInvalid, T(0), 0};
  if (convex_hull_rejects(g)) return {};
  Bernstein<N, T> work = g, left{}, right{};
  T lo = T(0), hi = T(1);
  T estimate = T(-1);
  const int budget = opt.budget();
  int it = 0;
  // Invariant: g has no root in [0, lo); `work` is g on [lo, hi].
  while (true) {
    if (convex_hull_rejects(work)) { // [lo, hi] is root-free: continue on [hi, 1]
      if (!(hi < T(1))) return {RootStatus::kMiss, T(0), it};
      lo = hi;
      hi = T(1);
      work = restrict_right(g, lo);
      if (convex_hull_rejects(work)) return {RootStatus::kMiss, T(0), it};
    }
    if (work[0] == T(0)) return make_hit(lo, it);
    const T t = first_polygon_crossing(work);
    const T next = lo + t * (hi - lo);
    const bool converged = opt.converged(abs_value(next - estimate));
    const bool certified = sign_of(work[N]) != sign_of(work[0]); // work[0] != 0 here
    estimate = next;
    if (!(t < T(1))) return make_hit(estimate, it); // polygon first reaches 0 at its end: g(hi) = 0
    if (certified && (it >= budget || converged)) return make_hit(estimate, it);
    if (it >= RootOptions<T>::kMaxIterations) return make_hit(estimate, it); // tangential contact
    split(work, t, left, right);
    ++it;
    if (!convex_hull_rejects(left)) {
      work = left;
      hi = next;
    } else {
      work = right;
      lo = next;
    }
  }
}

} // namespace waveiso
