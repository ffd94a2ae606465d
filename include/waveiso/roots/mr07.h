// [MR07] Mørken & Reimers, "An unconditionally convergent method for computing zeros of splines
// and polynomials", Math. Comp. 76 (2007).
//
// View g as a spline of degree N on the knots 0^(N+1) 1^(N+1); its control polygon joins
// (ξ_i, c_i) with the Greville abscissae ξ_i = (τ_{i+1} + ... + τ_{i+N}) / N. Insert a knot at
// the first zero of the control polygon (Boehm's algorithm) and repeat: the first zero of the
// polygon converges to the first zero of the spline. Knots and coefficients grow by one per
// iteration, so storage is sized by the compile-time capacity kCapacity (iterations beyond it
// are not run: the paper's "memory grows per step"). One iteration = one knot insertion.
// Error estimate for the tolerance mode: convergence is linear, so with Δ the last change of the
// polygon's zero and ρ = Δ / Δ_previous, the estimate Δ/(1-ρ) (the whole geometric series) is
// used, never less than Δ. Δ alone stops far too early where ρ is close to 1 (grazing rays).
//
// Unlike LR81, RF and Sturm, MR07's hits are not certified: its convergence is linear and from
// one side, so no cheap bracket proves the polygon's zero to be a zero of g. With a small fixed
// budget a control polygon that dips below zero where g does not is reported as a hit (as in the
// paper). It is a comparison method (Table 2); the renderer's default is LR81.
#pragma once

#include "waveiso/roots/root_result.h"

namespace waveiso {

template <int N, int kCapacity = 32, class T>
WAVEISO_HD constexpr RootResult<T> find_first_root_mr07(const Bernstein<N, T>& g,
                                                        const RootOptions<T>& opt = {}) {
  if (!all_finite(g)) return {RootStatus::kInvalid, T(0), 0};
  if (convex_hull_rejects(g)) return {};
  constexpr int kMaxCoeffs = N + 1 + kCapacity;
  T c[kMaxCoeffs];
  T tau[kMaxCoeffs + N + 1];
  int m = N + 1; // number of coefficients; knots tau[0 .. m+N]
  for (int i = 0; i <= N; ++i) {
    c[i] = g[i];
    tau[i] = T(0);
    tau[N + 1 + i] = T(1);
  }
  const int budget = opt.budget() < kCapacity ? opt.budget() : kCapacity;
  T previous = T(0), previous_step = T(0); // valid from iterations 1 and 2 on
  for (int it = 0;; ++it) {
    // First zero of the control polygon. No sign change left means no root (convex hull of the
    // spline's pieces); a zero coefficient at a Greville point counts as a zero there.
    int i = -1;
    for (int j = 0; j + 1 < m && i < 0; ++j)
      if (c[j] == T(0) || (c[j] > T(0)) != (c[j + 1] > T(0)) || c[j + 1] == T(0)) i = j;
    if (i < 0) return {RootStatus::kMiss, T(0), it};
    T xi0 = T(0), xi1 = T(0);
    for (int r = 1; r <= N; ++r) {
      xi0 = xi0 + tau[i + r];
      xi1 = xi1 + tau[i + 1 + r];
    }
    xi0 = xi0 / T(N);
    xi1 = xi1 / T(N);
    T z = xi0;
    if (c[i] != T(0)) z = (c[i + 1] == T(0)) ? xi1 : T(xi0 + c[i] * (xi1 - xi0) / (c[i] - c[i + 1]));
    // A zero coefficient at a Greville point that is a knot of full multiplicity is the value of
    // g there (at s = 0 or s = 1): an exact root.
    const bool exact = (c[i] == T(0) && i == 0) || (c[i + 1] == T(0) && i + 1 == m - 1);
    const T step = abs_value(z - previous);
    const T ratio = (it >= 2 && previous_step > T(0)) ? step / previous_step : T(1);
    const bool converged = (step == T(0) && it >= 1) ||
                           (ratio < T(1) && opt.converged(step / (T(1) - ratio)));
    previous = z;
    previous_step = step;
    if (exact || it >= budget || converged) return make_hit(z, it);
    // Boehm knot insertion of z: find mu with tau[mu] <= z < tau[mu+1], N <= mu < m.
    int mu = N;
    while (mu + 1 < m && !(z < tau[mu + 1])) ++mu;
    if (tau[mu] == z) return make_hit(z, it); // z already a knot: converged to rounding
    for (int j = m; j > mu; --j) c[j] = c[j - 1];
    for (int j = mu; j >= mu - N + 1; --j) {
      const T w = (z - tau[j]) / (tau[j + N] - tau[j]);
      c[j] = w * c[j] + (T(1) - w) * c[j - 1];
    }
    for (int j = m + N; j > mu; --j) tau[j + 1] = tau[j];
    tau[mu + 1] = z;
    ++m;
  }
}

} // namespace waveiso
