// Root-finder options from Python and the per-cell results handed back to it, shared by
// first_root() and solve_cells().
//
// Status codes are those of RootStatus (MISS 0, HIT 1, INVALID 2, exported as module constants);
// s is NaN wherever the status is not HIT, so that a miss can never be read as a root at 0.
#pragma once

#include <cstdint>
#include <limits>

#include "errors.h"
#include "waveiso/roots/root_result.h"

namespace waveiso::python {

// ValueError unless 0 <= iterations <= RootOptions::kMaxIterations and tolerance is finite and
// >= 0. tolerance > 0 selects the tolerance mode (iterations is then ignored).
template <class T>
RootOptions<T> make_root_options(int iterations, double tolerance) {
  constexpr int kMax = RootOptions<T>::kMaxIterations;
  if (iterations < 0 || iterations > kMax)
    throw_value_error("iterations: expected 0..", kMax, ", got ", iterations);
  if (!(tolerance >= 0.0) || tolerance == std::numeric_limits<double>::infinity())
    throw_value_error("tolerance: expected a finite number >= 0, got ", tolerance);
  RootOptions<T> opt;
  opt.iterations = iterations;
  opt.tolerance = static_cast<T>(tolerance);
  return opt;
}

template <class T>
void store_root(const RootResult<T>& r, int8_t& status, T& s) {
  status = static_cast<int8_t>(r.status);
  s = r.hit() ? r.s : std::numeric_limits<T>::quiet_NaN();
}

} // namespace waveiso::python
