// One entry point for the four root finders, selected at compile time (Table 2).
#pragma once

#include "waveiso/roots/lr81.h"
#include "waveiso/roots/mr07.h"
#include "waveiso/roots/regula_falsi.h"
#include "waveiso/roots/root_result.h"
#include "waveiso/roots/sturm.h"

namespace waveiso {

enum class RootFinder { kLR81, kMR07, kRegulaFalsi, kSturm };

template <RootFinder F, int N, class T>
WAVEISO_HD constexpr RootResult<T> find_first_root(const Bernstein<N, T>& g,
                                                   const RootOptions<T>& opt = {}) {
  if constexpr (F == RootFinder::kLR81) return find_first_root_lr81(g, opt);
  else if constexpr (F == RootFinder::kMR07) return find_first_root_mr07(g, opt);
  else if constexpr (F == RootFinder::kRegulaFalsi) return find_first_root_regula_falsi(g, opt);
  else return find_first_root_sturm(g, opt);
}

// First root on a ray interval [t0, t1], with g parametrised by s = (t - t0) / (t1 - t0); the
// result's `s` is then the ray parameter t. An empty interval (t0 == t1) holds a root only if
// g(0) == 0; a reversed interval or a non-finite end is kInvalid: a caller's error, never a
// silent guess.
template <RootFinder F, int N, class T>
WAVEISO_HD constexpr RootResult<T> find_first_root_on(const Bernstein<N, T>& g, const T& t0,
                                                      const T& t1, const RootOptions<T>& opt = {}) {
  if (!is_finite_value(t0) || !is_finite_value(t1) || t1 < t0) return {RootStatus::kInvalid, t0, 0};
  if (t1 == t0) {
    if (!all_finite(g)) return {RootStatus::kInvalid, t0, 0};
    return g[0] == T(0) ? RootResult<T>{RootStatus::kHit, t0, 0} : RootResult<T>{};
  }
  RootResult<T> r = find_first_root<F>(g, opt);
  if (r.hit()) r.s = t0 + r.s * (t1 - t0);
  return r;
}

} // namespace waveiso
