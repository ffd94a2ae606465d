// The high-precision reference behind the error columns of Tables 1 and 2.
//
// With GMP, Exact is mpq_class. Every float is a dyadic rational, so the reference composes the
// very float inputs a method was given, and isolates roots, without any rounding: the measured
// error is the method's alone. Without GMP the reference falls back to long double (64-bit
// significand against float's 24) and the benchmarks say so.
#pragma once

#include <optional>

#include "waveiso/poly/polynomial.h"
#include "waveiso/roots/root_result.h"

#if WAVEISO_BENCH_HAS_GMP
#include <gmpxx.h>
#endif

namespace waveiso::bench {

#if WAVEISO_BENCH_HAS_GMP
using Exact = mpq_class;
inline constexpr const char* kExactName = "exact rationals (GMP mpq_class)";
inline double to_double(const Exact& x) { return x.get_d(); }
#else
using Exact = long double;
inline constexpr const char* kExactName = "long double (GMP not found: not exact)";
inline double to_double(const Exact& x) { return static_cast<double>(x); }
#endif

inline Exact to_exact(float x) { return Exact(static_cast<double>(x)); }

namespace detail {

// Subdivision depth of the reference root: the root is known to within 2^-51 of [0, 1].
inline constexpr int kReferenceDepth = 50;

// First root of the polynomial whose piece on [lo, lo + width] is g. Descartes' rule for the
// Bernstein basis (the number of roots in the open interval is at most the number of sign changes
// of the coefficients) proves a piece root-free; pieces are searched left half first.
template <int N>
std::optional<Exact> first_root_on(const Bernstein<N, Exact>& g, const Exact& lo,
                                   const Exact& width, int depth) {
  if (g[0] == Exact(0)) return lo;
  if (sign_changes(g) == 0) {
    if (g[N] == Exact(0)) return Exact(lo + width);
    return std::nullopt;
  }
  const Exact half = width / Exact(2);
  // A piece this small that still has sign changes holds a root or a tangential contact (which
  // may count either way, DESIGN §1): its midpoint is the root to within 2^-51.
  if (depth == kReferenceDepth) return Exact(lo + half);
  const Exact mid(Exact(1) / Exact(2)); // a named value: gmpxx's quotient is an expression type
  Bernstein<N, Exact> left{}, right{};
  split(g, mid, left, right);
  if (auto r = first_root_on(left, lo, half, depth + 1)) return r;
  return first_root_on(right, Exact(lo + half), half, depth + 1);
}

} // namespace detail

// The first root of g in [0, 1], or nullopt when there is none.
template <int N>
std::optional<double> reference_first_root(const Bernstein<N, Exact>& g) {
  const auto r = detail::first_root_on(g, Exact(0), Exact(1), 0);
  if (!r) return std::nullopt;
  return to_double(*r);
}

} // namespace waveiso::bench
