// The display gamma by table (include/waveiso/render/gamma.h) is exactly round(255 · v^(1/2.2)),
// against the formula in double precision: at every threshold and its neighbours, at both ends
// of every bucket (which with ordered thresholds leaves no float between them unchecked), and on
// a million random floats; and within one byte of the powf formula it replaced.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "waveiso/render/gamma.h"

namespace waveiso {
namespace {

int reference(float v) { return int(std::floor(255.0 * std::pow(double(v), 1.0 / 2.2) + 0.5)); }

float from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

std::uint32_t bits_of(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

TEST(Gamma, ThresholdsAreWhereTheFormulaSteps) {
  const detail::GammaTable& table = detail::kGammaTable;
  for (int b = 1; b <= 255; ++b) {
    const float t = table.threshold(b);
    ASSERT_EQ(reference(t), b) << b;
    ASSERT_EQ(reference(std::nextafter(t, 0.0f)), b - 1) << b;
    if (b > 1) {
      ASSERT_LT(table.threshold(b - 1), t);
    }
    const std::uint32_t centre = bits_of(t);
    for (std::uint32_t d = 0; d <= 64; ++d) { // the floats around each step
      for (const float v : {from_bits(centre - d), from_bits(centre + d)}) {
        if (v < 1.0f) {
          ASSERT_EQ(int(gamma_byte(v)), reference(v)) << v;
        }
      }
    }
  }
}

TEST(Gamma, EveryBucketEndIsExact) {
  using T = detail::GammaTable;
  for (std::uint32_t k = T::kFirstBucket; k < T::kEndBucket; ++k) {
    const float lo = from_bits(k << 16), hi = from_bits(((k + 1) << 16) - 1);
    ASSERT_EQ(int(gamma_byte(lo)), reference(lo)) << lo;
    ASSERT_EQ(int(gamma_byte(hi)), reference(hi)) << hi;
    ASSERT_LE(reference(hi) - reference(lo), 1) << "bucket " << k << " spans two steps";
  }
}

TEST(Gamma, RandomFloats) {
  std::mt19937 rng(2);
  std::uniform_int_distribution<std::uint32_t> pattern(0, bits_of(1.0f));
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  int differs_from_powf = 0;
  constexpr int kSamples = 1 << 20;
  for (int i = 0; i < kSamples; ++i) {
    const float v = i % 2 ? from_bits(pattern(rng)) : value(rng);
    ASSERT_EQ(int(gamma_byte(v)), reference(v)) << v;
    const int old = int(lroundf(255.0f * powf(v, 1.0f / 2.2f))); // the formula before the table
    ASSERT_LE(std::abs(old - int(gamma_byte(v))), 1) << v;
    differs_from_powf += old != int(gamma_byte(v));
  }
  EXPECT_LT(differs_from_powf, kSamples / 10000); // only powf's rounding at a step
}

TEST(Gamma, OutOfRangeAndSpecialValues) {
  EXPECT_EQ(gamma_byte(0.0f), 0);
  EXPECT_EQ(gamma_byte(-0.0f), 0);
  EXPECT_EQ(gamma_byte(-0.5f), 0);
  EXPECT_EQ(gamma_byte(std::nanf("")), 0);
  EXPECT_EQ(gamma_byte(0x1p-30f), 0);
  EXPECT_EQ(gamma_byte(1.0f), 255);
  EXPECT_EQ(gamma_byte(std::nextafter(1.0f, 0.0f)), 255);
  EXPECT_EQ(gamma_byte(1.5f), 255);
  EXPECT_EQ(gamma_byte(__builtin_huge_valf()), 255);
  EXPECT_EQ(gamma_byte(0.5f), reference(0.5f));
}

} // namespace
} // namespace waveiso
