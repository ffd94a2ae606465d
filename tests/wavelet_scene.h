// What the wavelet reconstruction tests of both suites share (tests/cpp/test_gather_job.cpp on
// the host, tests/cuda/test_cuda_wavelet.cpp on a GPU): the volume, the frames of their sequences
// and the comparison of two reconstructions.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "../src/core/volume.h"
#include "../src/cpu/lod_reconstruction.h"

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

// One frame of a reconstruction sequence: where the eye is, the LOD's ε, and whether the device
// (or its host stand-in) reconstructs it rather than the CPU.
struct LodFrame {
  Vec3<double> eye;
  float epsilon;
  bool on_device;
  const char* name;
};

// Two reconstructions of one hierarchy agree: the same chunks valid, every coefficient within
// `rel_tol` of its level's largest magnitude (0: equal), the same octree stop flags.
inline void expect_same_reconstruction(const LodReconstruction& a, const LodReconstruction& b, float rel_tol) {
  for (int l = 0; l <= a.hierarchy().levels(); ++l) {
    const LevelLayout& lay = a.hierarchy().layout(l);
    for (std::int64_t c = 0; c < lay.chunk_count(); ++c) ASSERT_EQ(a.chunk_valid(l, c), b.chunk_valid(l, c));
    const std::vector<float>& x = a.coefficients(l);
    const std::vector<float>& y = b.coefficients(l);
    ASSERT_EQ(x.size(), y.size());
    float scale = 0;
    for (float f : x) scale = std::max(scale, std::fabs(f));
    for (std::size_t i = 0; i < x.size(); ++i)
      ASSERT_NEAR(x[i], y[i], rel_tol * scale) << "level " << l << ", node " << i;
  }
  const OctreeView& ta = a.view().level[0].tree;
  const OctreeView& tb = b.view().level[0].tree;
  for (std::int64_t i = 0; i < ta.node_count(); ++i) ASSERT_EQ(ta.stop[i], tb.stop[i]) << "octree node " << i;
}

} // namespace waveiso::test
