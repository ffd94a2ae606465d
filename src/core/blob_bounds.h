// Sizes and offsets of the pointer-free blobs (scene_blob.h, hierarchy_blob.h): sections aligned
// to kBlobAlign, and the arithmetic that validates a header read from memory without overflow,
// since a corrupt header holds any numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace waveiso::blob {

inline constexpr std::size_t kBlobAlign = 256; // cudaMalloc's alignment; every section starts on it

inline std::uint64_t aligned(std::uint64_t offset) { return (offset + kBlobAlign - 1) / kBlobAlign * kBlobAlign; }

// The product of a header's sizes, UINT64_MAX on overflow, which no real size equals.
inline std::uint64_t product(std::initializer_list<std::uint64_t> factors) {
  std::uint64_t p = 1;
  for (const std::uint64_t f : factors)
    if (__builtin_mul_overflow(p, f, &p)) return UINT64_MAX;
  return p;
}

// Whether [offset, offset + bytes) lies inside a blob of `total` bytes (without overflow).
inline bool inside(std::uint64_t offset, std::uint64_t bytes, std::uint64_t total) {
  return bytes <= total && offset <= total - bytes;
}

} // namespace waveiso::blob

namespace waveiso {
using blob::kBlobAlign;
} // namespace waveiso
