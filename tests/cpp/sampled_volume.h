// Volumes from a formula, for the renderer's equivalence tests (test_cell_cache.cpp,
// test_ray_cone.cpp): the sample (i, j, k) is f(i, j, k), the origin off zero so that world and
// index space differ.
#pragma once

#include <cmath>
#include <vector>

#include "../../src/core/volume.h"
#include "waveiso/render/camera.h"

namespace waveiso::test {

template <class F>
Volume sampled(const int (&n)[3], Vec3<double> spacing, F f) {
  std::vector<float> v(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) v[(std::size_t(k) * n[1] + j) * n[0] + i] = float(f(i, j, k));
  return Volume::from_samples(v.data(), n[0], n[1], n[2], spacing, {-2.0, 1.0, 0.5});
}
template <class F>
Volume sampled(int n, Vec3<double> spacing, F f) {
  return sampled({n, n, n}, spacing, f);
}

// The distance to (23.6, 24.2, 23.1) on 48³ samples: smooth, so that view-dependent wavelet
// reconstruction leaves much of it at coarse levels (the multiresolution equivalence tests).
inline Volume distance_ball() {
  return sampled(48, {1, 1, 1}, [](int i, int j, int k) {
    return std::sqrt((i - 23.6) * (i - 23.6) + (j - 24.2) * (j - 24.2) + (k - 23.1) * (k - 23.1));
  });
}

// The multiresolution tests' view of distance_ball(): the camera looks at its centre from 64
// voxels away; at ε = 0.075 and iso 12 the reconstruction leaves much of it at coarse levels.
inline Vec3<double> distance_ball_centre(const Volume& v) {
  return {v.origin().x + 23.5, v.origin().y + 23.5, v.origin().z + 23.5};
}
inline Vec3<double> distance_ball_lod_eye(const Volume& v) {
  return distance_ball_centre(v) + Vec3<double>{-64.0, -4.0, 7.0};
}
inline Camera distance_ball_lod_camera(const Volume& v) {
  return Camera{distance_ball_lod_eye(v), distance_ball_centre(v), {0, 0, 1}, 35.0, 120, 90};
}

} // namespace waveiso::test
