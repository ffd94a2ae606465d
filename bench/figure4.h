// The paper's Figure 4 surfaces as coefficients (the examples of
// python/waveiso/surface_examples.py), two of higher degree, and the default view of each, for the C++ benchmarks and
// tests: bench/surface_bench (CPU), bench/cuda/cuda_surface_bench and tests/cuda (GPU).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "../src/core/surface.h"
#include "waveiso/render/camera.h"

namespace waveiso::bench {

struct Example {
  const char* label;
  const char* formula;
  std::vector<double> c; // dense c[i][j][k]
  int shape[3];
  double half; // the box is [-half, half]^3 (the examples of python/waveiso/surface_examples.py)

  AlgebraicSurface surface() const { return AlgebraicSurface(c.data(), shape, {-half, -half, -half}, {half, half, half}); }
};

// term list -> dense coefficients
inline Example example(const char* label, const char* formula, std::vector<std::array<double, 4>> terms, double half) {
  Example e{label, formula, {}, {1, 1, 1}, half};
  for (const auto& t : terms)
    for (int a = 0; a < 3; ++a) e.shape[a] = std::max(e.shape[a], int(t[a + 1]) + 1);
  e.c.assign(std::size_t(e.shape[0]) * e.shape[1] * e.shape[2], 0.0);
  for (const auto& t : terms) {
    const std::size_t i = std::size_t(t[1]), j = std::size_t(t[2]), k = std::size_t(t[3]);
    e.c[(i * std::size_t(e.shape[1]) + j) * std::size_t(e.shape[2]) + k] += t[0];
  }
  return e;
}

inline std::vector<Example> figure4() {
  return {
      example("(a)", "x + y + z + xyz - 1",
              {{1, 1, 0, 0}, {1, 0, 1, 0}, {1, 0, 0, 1}, {1, 1, 1, 1}, {-1, 0, 0, 0}}, 2.0),
      example("(b)", "4(x²+y²+z²) + 16xyz + (xyz)² - 1",
              {{4, 2, 0, 0}, {4, 0, 2, 0}, {4, 0, 0, 2}, {16, 1, 1, 1}, {1, 2, 2, 2}, {-1, 0, 0, 0}}, 1.5),
      example("(c)", "x²+y²+z² - (xyz)³ - x²y - 1",
              {{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 3, 3, 3}, {-1, 2, 1, 0}, {-1, 0, 0, 0}}, 1.5),
  };
}

// Beyond Figure 4, for the kernels with run-time loop bounds: total degrees 12 and 18 (tensor
// degrees 4 and 6), both in a box of half side 1.5.
inline std::vector<Example> high_degree() {
  return {
      example("d12", "x^4 + y^4 + z^4 - 2x^2y^2 + xyz/2 + 0.3(xyz)^4 - 1",
              {{1, 4, 0, 0}, {1, 0, 4, 0}, {1, 0, 0, 4}, {-2, 2, 2, 0}, {0.5, 1, 1, 1}, {0.3, 4, 4, 4}, {-1, 0, 0, 0}},
              1.5),
      example("d18", "x^2 + y^2 + z^2 - (xyz)^6/5 - 1",
              {{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-0.2, 6, 6, 6}, {-1, 0, 0, 0}}, 1.5),
  };
}

// Camera.framing's default view (python/waveiso/render.py): the box centre from `direction`
// (default: from the front, right and above; Figure 4 (d) looks from the opposite side), z up,
// fov 30, at the distance where the bounding sphere fits the image.
inline Camera framing(double half, int size, Vec3<double> direction = {0.47, -0.67, 0.5}) {
  const double pi = 3.14159265358979323846, fov = 30.0;
  const Vec3<double> dir = normalize(direction);
  const double radius = half * std::sqrt(3.0), dist = radius / std::sin(fov * pi / 360.0);
  return Camera{dist * dir, {0, 0, 0}, {0, 0, 1}, fov, size, size};
}

} // namespace waveiso::bench
