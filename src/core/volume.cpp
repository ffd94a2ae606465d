#include "volume.h"

#include "float32_precision.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace waveiso {

namespace {
void check_placement(int nx, int ny, int nz, Vec3<double> spacing, Vec3<double> origin) {
  const int n[3] = {nx, ny, nz};
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (n[a] < 2)
      throw std::invalid_argument(std::string("volume needs at least 2 samples along ") + axis[a] +
                                  ", found " + std::to_string(n[a]));
    if (!(std::isfinite(spacing[a]) && spacing[a] > 0.0))
      throw std::invalid_argument(std::string("spacing along ") + axis[a] +
                                  " must be finite and > 0, found " + std::to_string(spacing[a]));
    if (!std::isfinite(origin[a]))
      throw std::invalid_argument(std::string("origin along ") + axis[a] + " is not finite");
    if (!std::isfinite(origin[a] + (n[a] - 1) * spacing[a]))
      throw std::invalid_argument(std::string("the volume's extent along ") + axis[a] +
                                  " is not finite (origin + (n - 1) spacing overflows)");
    if (n[a] > kMaxVolumeSide)
      throw std::invalid_argument(std::string("volume too long along ") + axis[a] + ": " + std::to_string(n[a]) +
                                  " samples, at most " + std::to_string(kMaxVolumeSide) +
                                  " (cell coordinates are float32)");
    // Rays run in float32 cell coordinates (1 / spacing per world unit) and depths are float32
    // world distances: a spacing or an extent beyond float32's range gives infinite directions.
    char text[200];
    if (!std::isnormal(float(spacing[a])) || !std::isnormal(float(1.0 / spacing[a]))) {
      std::snprintf(text, sizeof text, "spacing along %c of %g lies beyond float32's range, in which waveiso "
                    "computes: give it in another unit", axis[a], spacing[a]);
      throw std::invalid_argument(text);
    }
    if (!std::isfinite(float(std::fabs(origin[a]) + (n[a] - 1) * spacing[a]))) {
      std::snprintf(text, sizeof text, "the volume's extent along %c (origin %g, %d samples %g apart) lies beyond "
                    "float32's range, in which waveiso computes: move the origin or use another unit", axis[a],
                    origin[a], n[a], spacing[a]);
      throw std::invalid_argument(text);
    }
  }
  if (std::int64_t(nx) * ny * nz > (std::int64_t(1) << 34))
    throw std::invalid_argument("volume too large (more than 2^34 samples)");
}

// Why sample (i, j, k), `value` as given, is not finite once in float32: it was not, or it lies
// beyond float32's range (a float64 sample), in which every frame is computed.
std::string not_finite_sample(double value, std::int64_t i, std::int64_t j, std::int64_t k) {
  std::string message = "volume sample (x=" + std::to_string(i) + ", y=" + std::to_string(j) + ", z=" +
                        std::to_string(k) + ")";
  if (!std::isfinite(value)) return message + " is not finite";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return message + " = " + text + " lies beyond float32's range (±3.40282e+38), in which waveiso computes: " +
         float32_hint(std::fabs(value), std::fabs(value), value);
}
} // namespace

template <class Sample>
Volume Volume::from_samples(const Sample* samples, int nx, int ny, int nz, Vec3<double> spacing,
                            Vec3<double> origin) {
  check_placement(nx, ny, nz, spacing, origin);
  Volume v;
  v.n_[0] = nx;
  v.n_[1] = ny;
  v.n_[2] = nz;
  v.spacing_ = spacing;
  v.origin_ = origin;
  const int p = kGridPad;
  const std::int64_t px = nx + 2 * p, py = ny + 2 * p, pz = nz + 2 * p;
  v.padded_.resize(static_cast<std::size_t>(px * py * pz));
  float lo = INFINITY, hi = -INFINITY;
  double given_lo = INFINITY, given_hi = -INFINITY; // of float64 samples, before rounding
  for (std::int64_t k = 0; k < pz; ++k) {
    const std::int64_t sk = std::clamp<std::int64_t>(k - p, 0, nz - 1);
    for (std::int64_t j = 0; j < py; ++j) {
      const std::int64_t sj = std::clamp<std::int64_t>(j - p, 0, ny - 1);
      const Sample* row = samples + (sk * ny + sj) * nx;
      float* out = v.padded_.data() + (k * py + j) * px;
      for (std::int64_t i = 0; i < px; ++i) out[i] = float(row[std::clamp<std::int64_t>(i - p, 0, nx - 1)]);
      if (k == sk + p && j == sj + p) { // an interior row: validate and take the range
        for (std::int64_t i = 0; i < nx; ++i) {
          const float x = out[i + p];
          if (!std::isfinite(x)) throw std::invalid_argument(not_finite_sample(double(row[i]), i, sj, sk));
          lo = std::min(lo, x);
          hi = std::max(hi, x);
          if constexpr (std::is_same_v<Sample, double>) {
            given_lo = std::min(given_lo, row[i]);
            given_hi = std::max(given_hi, row[i]);
          }
        }
      }
    }
  }
  // A cell's polynomial along a ray has coefficients up to about 2^27 times its samples' (the
  // B-spline to Bernstein constants and the composition's sums and binomials, tri-cubic), and
  // f - iso is up to twice the largest sample: below 2^96, that stays below float32's 2^128.
  // Measured: tri-cubic frames lose hits from samples of about 2^117 on.
  constexpr float kLargestSample = 0x1p96f;
  if (std::max(-lo, hi) > kLargestSample) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "volume samples up to %.6g in magnitude exceed 2^96 (%.6g), beyond which a cell's polynomial may "
                  "overflow float32, in which waveiso computes: rescale the samples and the isovalue",
                  double(std::max(-lo, hi)), double(kLargestSample));
    throw std::invalid_argument(text);
  }
  if (lo == hi && given_lo < given_hi) { // a field float32 cannot tell from a constant
    char text[160];
    std::snprintf(text, sizeof text, "volume samples from %.17g to %.17g all round to %.9g in float32", given_lo,
                  given_hi, double(lo));
    throw std::invalid_argument(std::string(text) + ", in which waveiso computes: " +
                                float32_hint(std::max(-given_lo, given_hi), given_hi - given_lo, given_lo));
  }
  v.min_ = lo;
  v.max_ = hi;
  return v;
}

CoefficientGrid Volume::grid() const {
  CoefficientGrid g;
  g.data = padded_.data();
  for (int a = 0; a < 3; ++a) g.n[a] = n_[a];
  g.stride_y = n_[0] + 2 * kGridPad;
  g.stride_z = g.stride_y * (n_[1] + 2 * kGridPad);
  return g;
}

template Volume Volume::from_samples(const std::uint8_t*, int, int, int, Vec3<double>, Vec3<double>);
template Volume Volume::from_samples(const std::uint16_t*, int, int, int, Vec3<double>, Vec3<double>);
template Volume Volume::from_samples(const std::int16_t*, int, int, int, Vec3<double>, Vec3<double>);
template Volume Volume::from_samples(const float*, int, int, int, Vec3<double>, Vec3<double>);
template Volume Volume::from_samples(const double*, int, int, int, Vec3<double>, Vec3<double>);

} // namespace waveiso
