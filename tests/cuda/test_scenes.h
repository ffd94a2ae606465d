// Scenes on which the CUDA renderer is compared with the CPU renderer: a sphere (smooth, one
// silhouette, anisotropic spacing and an offset origin), Marschner–Lobb (many folds and
// silhouettes: where rounding differences show first) and the paper's Bucky when the shared
// data is present; and the render settings the tests run on them.
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "../../src/core/volume.h"
#include "../../src/cpu/render.h"
#include "../r2_sphere.h"
#include "waveiso/render/camera.h"

namespace waveiso::test {

struct Scene {
  std::string name;
  Volume volume;
  float iso;
  Camera camera;
};

// The r² sphere of tests/cpp/test_render.cpp.
inline Scene sphere_scene(int degree, int width, int height) {
  const R2Sphere s;
  return {"sphere", s.volume(), float(R2Sphere::iso(degree)),
          Camera{{50, -30, 20}, s.world_centre(), {0, 0, 1}, 40.0, width, height}};
}

// Marschner & Lobb (1994), f_M = 6, alpha = 0.25, on [-1, 1]^3 scaled to 0..255; iso 127.5.
inline Scene marschner_lobb_scene(int n, int width, int height) {
  constexpr double kPi = 3.14159265358979323846, kFm = 6.0, kAlpha = 0.25;
  std::vector<float> f(std::size_t(n) * n * n);
  const auto coord = [n](int i) { return -1.0 + 2.0 * i / (n - 1); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = coord(i), y = coord(j), z = coord(k);
        const double rho = std::cos(2.0 * kPi * kFm * std::cos(kPi * std::sqrt(x * x + y * y) / 2.0));
        f[(std::size_t(k) * n + j) * n + i] =
            float(255.0 * (1.0 - std::sin(kPi * z / 2.0) + kAlpha * (1.0 + rho)) / (2.0 * (1.0 + kAlpha)));
      }
  const double m = 0.5 * (n - 1);
  return {"marschner-lobb", Volume::from_samples(f.data(), n, n, n, {1, 1, 1}, {0, 0, 0}), 127.5f,
          Camera{{m + 1.6 * n, m - 1.3 * n, m + 1.1 * n}, {m, m, m}, {0, 0, 1}, 35.0, width, height}};
}

// Every composition of `compositions` times every root finder, then the sampling method.
inline std::vector<RenderSettings> configurations(const std::vector<Composition>& compositions) {
  std::vector<RenderSettings> out;
  for (Composition c : compositions)
    for (RootFinder f : {RootFinder::kLR81, RootFinder::kMR07, RootFinder::kRegulaFalsi, RootFinder::kSturm}) {
      RenderSettings s;
      s.composition = c;
      s.root_finder = f;
      out.push_back(s);
    }
  RenderSettings s;
  s.method = Method::kSampling;
  out.push_back(s);
  return out;
}

// The shared data directory: $WAVEISO_SHARED_DATA, else the one beside the repository.
inline std::string shared_data_dir() {
  if (const char* env = std::getenv("WAVEISO_SHARED_DATA"); env && *env) return env;
  return WAVEISO_TEST_DATA_DIR;
}

// Bucky (32³ uint8, iso 51 from the NVIDIA sample), or nothing when the file is absent.
inline std::optional<Scene> bucky_scene(int width, int height) {
  std::ifstream in(shared_data_dir() + "/bucky_32x32x32_uint8.raw", std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() != 32u * 32u * 32u) return std::nullopt;
  return Scene{"bucky", Volume::from_samples(bytes.data(), 32, 32, 32, {1, 1, 1}, {0, 0, 0}), 51.0f,
               Camera{{60, -35, 45}, {15.5, 15.5, 15.5}, {0, 0, 1}, 30.0, width, height}};
}

} // namespace waveiso::test
