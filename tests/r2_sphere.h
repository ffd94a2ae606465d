// The sphere that both renderers' C++ suites check: a sampled r² field F_i = |i - c|² (tests/cpp/
// test_render.cpp explains why its isosurface is a sphere exactly), with anisotropic spacing and
// an offset origin; tests/cpp/test_render.cpp against the analytic depth, tests/cuda/test_scenes.h
// the CUDA renderer against the CPU.
#pragma once

#include <cstddef>
#include <vector>

#include "../src/core/volume.h"

namespace waveiso::test {

// F_i = |i - c|² on n³ samples.
inline Volume r2_volume(int n, Vec3<double> c, Vec3<double> spacing, Vec3<double> origin) {
  std::vector<float> f(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        f[(std::size_t(k) * n + j) * n + i] =
            float((i - c.x) * (i - c.x) + (j - c.y) * (j - c.y) + (k - c.z) * (k - c.z));
  return Volume::from_samples(f.data(), n, n, n, spacing, origin);
}

// The sphere of radius 9 around `centre` (index space) in a 32³ r² field.
struct R2Sphere {
  static constexpr int kSamples = 32;
  static constexpr double kRadius = 9.0;
  Vec3<double> centre{15.5, 16.0, 15.25}, spacing{1.0, 1.25, 0.8}, origin{-3.0, 2.0, 1.0};

  Volume volume() const { return r2_volume(kSamples, centre, spacing, origin); }
  // A degree-d B-spline of the field adds (d+1)/4 to it.
  static double iso(int degree) { return kRadius * kRadius + (degree + 1) / 4.0; }
  Vec3<double> world_centre() const {
    return {origin.x + centre.x * spacing.x, origin.y + centre.y * spacing.y, origin.z + centre.z * spacing.z};
  }
};

} // namespace waveiso::test
