// Volumes from a formula, for the renderer's equivalence tests (test_cell_cache.cpp,
// test_ray_cone.cpp): the sample (i, j, k) is f(i, j, k), the origin off zero so that world and
// index space differ.
#pragma once

#include <cmath>
#include <vector>

#include "../../src/core/volume.h"

namespace waveiso::test {

template <class F>
Volume sampled(int n, Vec3<double> spacing, F f) {
  std::vector<float> v(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v[(std::size_t(k) * n + j) * n + i] = float(f(i, j, k));
  return Volume::from_samples(v.data(), n, n, n, spacing, {-2.0, 1.0, 0.5});
}

// The distance to (23.6, 24.2, 23.1) on 48³ samples: smooth, so that view-dependent wavelet
// reconstruction leaves much of it at coarse levels (the multiresolution equivalence tests).
inline Volume distance_ball() {
  return sampled(48, {1, 1, 1}, [](int i, int j, int k) {
    return std::sqrt((i - 23.6) * (i - 23.6) + (j - 24.2) * (j - 24.2) + (k - 23.1) * (k - 23.1));
  });
}

} // namespace waveiso::test
