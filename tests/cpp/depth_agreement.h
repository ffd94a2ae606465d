// A rendered frame's depths against an analytic first-hit depth per pixel (the renderers' sphere
// tests, tests/cpp/test_render.cpp and tests/cpp/test_algebraic.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "waveiso/render/camera.h"

namespace waveiso::test {

struct DepthAgreement {
  int mismatched = 0; // pixels where exactly one of the frame and the reference is a hit
  int compared = 0;   // pixels where both are
  double worst = 0;   // the largest depth difference among those
};

// `reference(dir)`: the analytic depth along the unit direction of a pixel's centre ray, or
// infinity for a miss.
template <class Reference>
DepthAgreement compare_depths(const Camera& camera, const std::vector<float>& depth, Reference reference) {
  const CameraFrame cf = make_camera_frame(camera);
  DepthAgreement a;
  for (int r = 0; r < camera.height; ++r)
    for (int col = 0; col < camera.width; ++col) {
      const double ref = reference(cf.direction(r, col));
      const float got = depth[std::size_t(r) * camera.width + col];
      if (std::isinf(ref) != std::isinf(got)) {
        ++a.mismatched;
        continue;
      }
      if (std::isinf(ref)) continue;
      ++a.compared;
      a.worst = std::max(a.worst, std::abs(double(got) - ref));
    }
  return a;
}

} // namespace waveiso::test
