// The volume the benchmarks take their cells from: the paper's Bucky (32^3 uint8, from the shared
// data directory) or, where that is absent, a generated Marschner–Lobb volume of the same size.
// The benchmarks say which one they used; they never fail for want of data. Also the head of the
// JSON record of the benchmarks on its cells.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "report.h"

namespace waveiso::bench {

struct Volume {
  std::string name;     // what the tables print
  bool is_real = false; // false: the generated fallback
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> data; // [z][y][x], x fastest (DESIGN §1)
  float iso = 0.0f;        // an isovalue that gives many hits

  // Sample (i, j, k) with indices clamped to the array (DESIGN §1, mode "nearest").
  float at(int i, int j, int k) const {
    const auto clamp = [](int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); };
    const std::size_t x = static_cast<std::size_t>(clamp(i, nx));
    const std::size_t y = static_cast<std::size_t>(clamp(j, ny));
    const std::size_t z = static_cast<std::size_t>(clamp(k, nz));
    return data[(z * static_cast<std::size_t>(ny) + y) * static_cast<std::size_t>(nx) + x];
  }
};

// The head of the JSON record of a benchmark on the cells of `vol` (compose, roots, unroll): what
// ran, on which machine, on which volume; the benchmark adds its own settings and results.
inline Json volume_record(const std::string& benchmark, const Volume& vol) {
  return Json::object()
      .set("benchmark", benchmark)
      .set("machine", machine_json())
      .set("volume", vol.name)
      .set("real_volume", vol.is_real)
      .set("isovalue", vol.iso);
}

// Marschner & Lobb (1994) test signal on [-1, 1]^3 (f_M = 6, alpha = 0.25), scaled to 0..255
// like a uint8 scan; its standard isovalue 0.5 becomes 127.5.
inline Volume marschner_lobb_volume(int n) {
  constexpr double kPi = 3.141592653589793, kFm = 6.0, kAlpha = 0.25;
  Volume v;
  v.name = "Marschner-Lobb " + std::to_string(n) + "^3 (generated: data directory not found)";
  v.nx = v.ny = v.nz = n;
  v.iso = 127.5f;
  v.data.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) *
                 static_cast<std::size_t>(n));
  const auto coord = [n](int i) { return -1.0 + 2.0 * i / (n - 1); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = coord(i), y = coord(j), z = coord(k);
        const double rho_r =
            std::cos(2.0 * kPi * kFm * std::cos(kPi * std::sqrt(x * x + y * y) / 2.0));
        const double f =
            (1.0 - std::sin(kPi * z / 2.0) + kAlpha * (1.0 + rho_r)) / (2.0 * (1.0 + kAlpha));
        v.data.push_back(static_cast<float>(255.0 * f));
      }
  return v;
}

// Bucky from `data_dir` (MANIFEST.tsv: bucky_32x32x32_uint8.raw, isovalue hint 0.2 -> 51), or the
// Marschner–Lobb fallback when the file is missing or has the wrong size.
inline Volume load_bench_volume(const std::string& data_dir) {
  constexpr int kN = 32;
  std::ifstream in(data_dir + "/bucky_32x32x32_uint8.raw", std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  if (bytes.size() != static_cast<std::size_t>(kN * kN * kN)) return marschner_lobb_volume(kN);
  Volume v;
  v.name = "Bucky 32^3 uint8 (" + data_dir + ")";
  v.is_real = true;
  v.nx = v.ny = v.nz = kN;
  v.data.assign(bytes.begin(), bytes.end());
  v.iso = 51.0f;
  return v;
}

} // namespace waveiso::bench
