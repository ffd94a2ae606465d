// The volume of the wavelet reconstruction tests of both suites (tests/cpp/test_gather_job.cpp
// on the host, tests/cuda/test_cuda_wavelet.cpp on a GPU).
#pragma once

#include <cmath>
#include <vector>

#include "../src/core/volume.h"

namespace waveiso::test {

// A ball (distance to `c`) with ripples: coarse wavelet levels really differ from level 0, and a
// view from near one side renders at mixed levels (tests of the wavelet reconstruction).
inline Volume rippled_ball(int n, Vec3<double> c) {
  std::vector<float> v(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = i - c.x, y = j - c.y, z = k - c.z;
        v[(std::size_t(k) * n + j) * n + i] =
            float(std::sqrt(x * x + y * y + z * z) + 1.5 * std::sin(0.7 * i) * std::cos(0.5 * j + 0.3 * k));
      }
  return Volume::from_samples(v.data(), n, n, n, {1, 1, 1}, {0, 0, 0});
}

} // namespace waveiso::test
