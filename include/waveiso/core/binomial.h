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

} // namespace waveiso
