// The display byte of a linear colour channel: round(255 · v^(1/2.2)), v in [0, 1].
//
// On the CPU by table, exactly rounded: the byte is the number of thresholds
// t_b = ((b − 1/2) / 255)^2.2 (b = 1..255, each the least float not below it, computed in
// double) that v reaches. A bucket table indexed by v's exponent and top 7 mantissa bits gives
// the count at the bucket's start; one bucket spans at most 0.66 of a byte of output (the one
// starting at v = 1/2, where a bucket is widest relative to v), so a single comparison with the
// next threshold finishes it. That replaced three powf and three lroundf calls per hit: one
// thread, the Figure 4 (a) frame at 768² went from 62.0 to 54.9 ms, (c) from 101.8 to 96.6 ms,
// Bucky at 1024×768 from 204 to 193 ms (tri-linear) and 306 to 294 ms (tri-cubic). CUDA threads
// compute the same rounding with powf (a device has no host table; a byte at a step may differ
// by one, as powf's rounding did before on the CPU).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "waveiso/core/config.h"

namespace waveiso {

namespace detail {

inline constexpr float kGammaExponent = 1.0f / 2.2f;

#ifndef __CUDA_ARCH__
class GammaTable {
 public:
  // Bucket k covers the floats whose bit pattern >> 16 is kFirstBucket + k: from 2^-24 (below
  // it every v gives 0: t_1 ≈ 2^-19.8) up to 1 (exclusive).
  static constexpr std::uint32_t kFirstBucket = 0x33800000u >> 16; // 2^-24
  static constexpr std::uint32_t kEndBucket = 0x3f800000u >> 16;   // 1.0
  static constexpr int kBuckets = int(kEndBucket - kFirstBucket);

  GammaTable() {
    for (int b = 1; b <= 255; ++b) {
      const double t = std::pow((b - 0.5) / 255.0, 2.2);
      float f = float(t);
      if (double(f) < t) f = std::nextafter(f, 2.0f);
      threshold_[b] = f;
    }
    threshold_[0] = 0.0f;
    threshold_[256] = __builtin_huge_valf(); // byte 255 has no next threshold
    int byte = 0;
    for (int k = 0; k < kBuckets; ++k) {
      const float lo = from_bits((kFirstBucket + std::uint32_t(k)) << 16);
      while (byte < 255 && lo >= threshold_[byte + 1]) ++byte;
      bucket_[k] = std::uint8_t(byte);
    }
  }

  WAVEISO_INLINE std::uint8_t byte(float v) const {
    if (!(v >= 0x1p-24f)) return 0; // NaN included
    if (v >= 1.0f) return 255;
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const int b = bucket_[(bits >> 16) - kFirstBucket];
    return std::uint8_t(b + (v >= threshold_[b + 1] ? 1 : 0));
  }

  float threshold(int b) const { return threshold_[b]; } // t_b for b = 1..255 (tests)

 private:
  static float from_bits(std::uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }

  float threshold_[257];
  std::uint8_t bucket_[kBuckets];
};

// Built once, at start-up (about 4 KB): no static initializer of another file may shade a
// pixel before it (none does).
inline const GammaTable kGammaTable;
#endif

} // namespace detail

// round(255 · v^(1/2.2)) for v in [0, 1]; 0 below (and for NaN), 255 above.
WAVEISO_HD inline std::uint8_t gamma_byte(float v) {
#ifdef __CUDA_ARCH__
  return v > 0.0f ? std::uint8_t(lroundf(255.0f * powf(fminf(v, 1.0f), detail::kGammaExponent))) : 0;
#else
  return detail::kGammaTable.byte(v);
#endif
}

} // namespace waveiso
