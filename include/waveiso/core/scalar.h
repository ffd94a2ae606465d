// The few scalar helpers the core needs, written so that any arithmetic type works: float,
// double, long double, an exact rational (tests) or an operation-counting type (benchmarks).
#pragma once

#include "waveiso/core/config.h"

namespace waveiso {

template <class T>
WAVEISO_HD constexpr T abs_value(const T& x) {
  return x < T(0) ? T(-x) : x;
}

// Finite and not NaN, without <cmath> (which is neither constexpr nor generic). For IEEE types
// x - x is 0 exactly when x is finite; NaN and ±inf give NaN, and NaN compares false.
template <class T>
WAVEISO_HD constexpr bool is_finite_value(const T& x) {
  return (x - x) == T(0);
}

// The smaller and the larger of two values, by one comparison. Not fminf/fmaxf: without
// -ffinite-math-only those are library calls on x86-64 (7 % of a tri-linear frame in perf), for
// NaN semantics the renderer does not need (its operands are never NaN). For NaN or equal
// operands (−0 and +0) the second one is returned.
template <class T>
WAVEISO_HD constexpr T min_value(T a, T b) {
  return a < b ? a : b;
}
template <class T>
WAVEISO_HD constexpr T max_value(T a, T b) {
  return a > b ? a : b;
}

// Sign as -1, 0, +1.
template <class T>
WAVEISO_HD constexpr int sign_of(const T& x) {
  return (T(0) < x) - (x < T(0));
}

} // namespace waveiso
