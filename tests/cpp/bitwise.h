// Bit-for-bit comparisons, for results that must be identical and not merely close.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

namespace waveiso::test {

inline std::uint32_t bits(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

inline bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

} // namespace waveiso::test
