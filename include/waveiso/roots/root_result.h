// The contract shared by all root finders (DESIGN §4; paper §3.3).
//
// Every finder takes a polynomial g on s in [0, 1] and looks for its *first* root there.
//   * Convex-hull reject first: if all Bernstein coefficients are strictly of one sign there is
//     no root. This rejects most cells and costs N comparisons.
//   * Never misses: an interval is discarded only when it provably holds no root, and intervals
//     are visited left to right, so the region left of the current one is root-free. A sign
//     change of g is therefore never missed, and the reported root is the first one up to the
//     finder's accuracy.
//   * Tangential (even-multiplicity) contacts may go either way (DESIGN §1): a control polygon
//     that touches zero without crossing may be reported as a hit near the contact.
//   * Defined results for bad input: a non-finite coefficient gives RootStatus::kInvalid, never a
//     hang or a root outside [0, 1]. g ≡ 0 reports a hit at s = 0 (the segment lies on the
//     surface).
// Accuracy is set by RootOptions: a fixed number of iterations (the paper's mode: 3–7 by degree),
// or, with tolerance > 0, iterate until the finder's own error estimate is below the tolerance
// (capped at kMaxIterations so that nothing can loop forever).
#pragma once

#include "waveiso/core/config.h"
#include "waveiso/core/scalar.h"
#include "waveiso/poly/polynomial.h"

namespace waveiso {

enum class RootStatus : unsigned char { kMiss, kHit, kInvalid };

template <class T>
struct RootResult {
  RootStatus status = RootStatus::kMiss;
  T s = T(0);         // the first root in [0, 1] when status == kHit
  int iterations = 0; // iterations spent (the finder's own unit, see each finder)
  WAVEISO_HD constexpr bool hit() const { return status == RootStatus::kHit; }
};

template <class T>
struct RootOptions {
  int iterations = 5;  // fixed iteration count (used when tolerance <= 0)
  T tolerance = T(0);  // > 0: iterate until the error estimate is below it (in units of s)
  static constexpr int kMaxIterations = 64;
  WAVEISO_HD constexpr int budget() const {
    const int n = tolerance > T(0) ? kMaxIterations : iterations;
    return n < 0 ? 0 : (n > kMaxIterations ? kMaxIterations : n);
  }
  WAVEISO_HD constexpr bool converged(const T& error_estimate) const {
    return tolerance > T(0) && error_estimate < tolerance;
  }
};

template <class T>
WAVEISO_HD constexpr RootResult<T> make_hit(const T& s, int iterations) {
  // Clamp guards against rounding just outside the interval (e.g. lo + t*(hi-lo) > 1).
  const T c = s < T(0) ? T(0) : (s > T(1) ? T(1) : s);
  return {RootStatus::kHit, c, iterations};
}

template <int N, class T>
WAVEISO_HD constexpr bool all_finite(const Bernstein<N, T>& b) {
  bool ok = true;
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) ok = ok && is_finite_value(b[i]);
  return ok;
}

template <int N, class T>
WAVEISO_HD constexpr bool all_finite(const Power<N, T>& a) {
  bool ok = true;
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) ok = ok && is_finite_value(a[i]);
  return ok;
}

// Convex hull property: a Bernstein polynomial whose coefficients are all > 0 (or all < 0) has
// no root in [0, 1]. Zero coefficients count as "may have a root".
template <int N, class T>
WAVEISO_HD constexpr bool convex_hull_rejects(const Bernstein<N, T>& b) {
  bool pos = true, neg = true;
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) {
    pos = pos && (b[i] > T(0));
    neg = neg && (b[i] < T(0));
  }
  return pos || neg;
}

// First crossing of zero by the control polygon, as a parameter in [0, 1]: the polygon joins
// (k/N, b_k). Precondition: b has a sign change and b[0] != 0.
template <int N, class T>
WAVEISO_HD constexpr T first_polygon_crossing(const Bernstein<N, T>& b) {
  const bool positive = b[0] > T(0);
  T t = T(1);
  bool found = false;
  WAVEISO_UNROLL
  for (int k = 1; k <= N; ++k) {
    if (!found && (positive ? !(b[k] > T(0)) : !(b[k] < T(0)))) {
      found = true;
      t = (T(k - 1) + b[k - 1] / (b[k - 1] - b[k])) * (T(1) / T(N));
    }
  }
  return t;
}

// Number of sign changes of the coefficient sequence, zeros skipped (Descartes' rule of signs
// for the Bernstein basis: an upper bound on the number of roots in (0, 1), of equal parity).
template <int N, class T>
WAVEISO_HD constexpr int sign_changes(const Bernstein<N, T>& b) {
  int changes = 0, last = 0;
  WAVEISO_UNROLL
  for (int i = 0; i <= N; ++i) {
    const int s = sign_of(b[i]);
    if (s != 0) {
      if (last != 0 && s != last) ++changes;
      last = s;
    }
  }
  return changes;
}

} // namespace waveiso
