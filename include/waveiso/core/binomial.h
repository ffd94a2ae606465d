// Binomial coefficients as compile-time constants.
#pragma once

#include "waveiso/core/config.h"

namespace waveiso {

WAVEISO_HD constexpr int binomial(int n, int k) {
  if (k < 0 || k > n) return 0;
  if (k > n - k) k = n - k;
  long long r = 1; // r = C(n-k+i, i) after step i: exact, and no overflow for the n used here
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return static_cast<int>(r);
}

static_assert(binomial(9, 4) == 126 && binomial(18, 9) == 48620 && binomial(3, 0) == 1);

// Pascal's triangle up to row N as a table, for loops whose index picks the coefficient:
// `constexpr BinomialTable<N> C = binomial_table<N>();` then C(n, k), a compile-time constant
// once the loop is unrolled. binomial() called with a loop index was left a run-time call with
// its own loop by GCC (3 % of a tri-cubic frame in perf, in the hit gradient's basis change).
template <int N>
struct BinomialTable {
  int c[N + 1][N + 1];
  WAVEISO_HD constexpr int operator()(int n, int k) const { return c[n][k]; }
};

template <int N>
WAVEISO_HD constexpr BinomialTable<N> binomial_table() {
  BinomialTable<N> t{};
  for (int n = 0; n <= N; ++n)
    for (int k = 0; k <= N; ++k) t.c[n][k] = binomial(n, k);
  return t;
}

static_assert(binomial_table<9>()(9, 4) == 126 && binomial_table<3>()(2, 3) == 0);

} // namespace waveiso
