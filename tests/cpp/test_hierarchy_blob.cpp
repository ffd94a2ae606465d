// The hierarchy blob (src/core/hierarchy_blob.h) that the CUDA reconstruction uploads: its
// layout and contents, and its validation. That reconstruction through a relocated copy equals
// the CPU's is tests/cpp/test_gather_job.cpp (its host stand-in for the device reads the blob).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../../src/core/hierarchy_blob.h"
#include "../wavelet_scene.h"

namespace waveiso {
namespace {

WaveletHierarchy blob_hierarchy(int degree, int levels) {
  return WaveletHierarchy::build(test::rippled_ball(37, {17.2, 19.9, 16.4}), degree, levels, 8);
}

TEST(HierarchyBlob, LayoutAndContents) {
  for (int degree = 1; degree <= 3; ++degree) {
    SCOPED_TRACE(degree);
    const WaveletHierarchy h = blob_hierarchy(degree, 2);
    const std::vector<std::byte> blob = make_hierarchy_blob(h);
    const HierarchyBlobHeader b = hierarchy_blob_layout(h);
    ASSERT_EQ(hierarchy_blob_problem(blob.data(), blob.size()), nullptr);
    EXPECT_EQ(blob.size(), b.bytes);
    EXPECT_EQ(b.bytes % kBlobAlign, 0u);
    EXPECT_EQ(b.levels, 2);
    EXPECT_EQ(b.chunk, 8);
    EXPECT_EQ(b.degree, degree);
    HierarchyBlobHeader stored;
    std::memcpy(&stored, blob.data(), sizeof stored);
    EXPECT_EQ(std::memcmp(&stored, &b, sizeof b), 0) << "the blob describes itself";
    // Relocated: the view points into the copy, at the hierarchy's own values.
    std::vector<std::byte> copy(blob.size() + kBlobAlign);
    std::byte* base = copy.data() + (kBlobAlign - reinterpret_cast<std::uintptr_t>(copy.data()) % kBlobAlign);
    std::memcpy(base, blob.data(), blob.size());
    const HierarchyBlobView v = hierarchy_view_at(b, base);
    EXPECT_EQ(reinterpret_cast<const std::byte*>(v.coarsest), base + b.coarsest_offset);
    EXPECT_EQ(b.coarsest_bytes, h.coarsest().size() * sizeof(float));
    EXPECT_EQ(std::memcmp(v.coarsest, h.coarsest().data(), b.coarsest_bytes), 0);
    for (int l = 1; l <= 2; ++l) {
      EXPECT_EQ(b.details_offset[l] % kBlobAlign, 0u);
      EXPECT_GT(b.details_bytes[l], 0u);
      EXPECT_EQ(std::memcmp(v.details[l], h.details(l, 0), b.details_bytes[l]), 0) << "level " << l;
      EXPECT_EQ(b.details_bytes[l], // every chunk: 8³ nodes × 7 bands
                std::uint64_t(h.layout(l).chunk_count()) * 512 * WaveletHierarchy::kDetailBands * sizeof(float));
      EXPECT_EQ(reinterpret_cast<const std::byte*>(v.details[l]), base + b.details_offset[l]);
    }
    EXPECT_EQ(v.details[0], nullptr);
    EXPECT_EQ(v.details[3], nullptr);
  }
}

TEST(HierarchyBlob, ALevelZeroHierarchyIsTheVolume) {
  // No details: the blob holds level 0 alone, and its samples are the volume's coefficients.
  const Volume volume = test::rippled_ball(37, {17.2, 19.9, 16.4});
  const WaveletHierarchy h = WaveletHierarchy::build(volume, 3, 0, 8);
  const std::vector<std::byte> blob = make_hierarchy_blob(h);
  ASSERT_EQ(hierarchy_blob_problem(blob.data(), blob.size()), nullptr);
  const HierarchyBlobHeader b = hierarchy_blob_layout(h);
  EXPECT_EQ(b.levels, 0);
  EXPECT_EQ(b.coarsest_bytes, h.coarsest().size() * sizeof(float));
  EXPECT_EQ(b.bytes, (b.coarsest_offset + b.coarsest_bytes + kBlobAlign - 1) / kBlobAlign * kBlobAlign);
  const HierarchyBlobView v = hierarchy_view_at(b, blob.data());
  for (int l = 0; l <= kMaxWaveletLevels; ++l) EXPECT_EQ(v.details[l], nullptr) << "level " << l;
  const LevelLayout& lay = h.layout(0);
  const CoefficientGrid g = volume.grid();
  int differ = 0;
  for (int k = 0; k < 37; ++k)
    for (int j = 0; j < 37; ++j)
      for (int i = 0; i < 37; ++i) {
        const std::size_t at = (std::size_t(k + kWaveletMargin) * lay.nodes(1) + std::size_t(j + kWaveletMargin)) *
                                   lay.nodes(0) + std::size_t(i + kWaveletMargin);
        differ += v.coarsest[at] != *g.at(i, j, k);
      }
  EXPECT_EQ(differ, 0) << "of 37³ samples";
}

TEST(HierarchyBlob, DamageIsDetected) {
  const WaveletHierarchy h = blob_hierarchy(2, 2);
  const std::vector<std::byte> good = make_hierarchy_blob(h);
  const auto damaged = [&](auto&& change) {
    std::vector<std::byte> b = good;
    HierarchyBlobHeader hd;
    std::memcpy(&hd, b.data(), sizeof hd);
    change(hd);
    std::memcpy(b.data(), &hd, sizeof hd);
    const char* p = hierarchy_blob_problem(b.data(), b.size());
    return std::string(p ? p : "(none)");
  };
  using H = HierarchyBlobHeader;
  EXPECT_EQ(std::string(hierarchy_blob_problem(good.data(), 10)), "hierarchy blob shorter than its header");
  EXPECT_EQ(std::string(hierarchy_blob_problem(good.data(), good.size() - kBlobAlign)),
            "hierarchy blob size differs from its header");
  EXPECT_EQ(damaged([](H& d) { d.magic ^= 1; }), "not a hierarchy blob (wrong magic number)");
  EXPECT_EQ(damaged([](H& d) { d.version = 7; }), "hierarchy blob of another version");
  EXPECT_EQ(damaged([](H& d) { d.degree = 4; }), "hierarchy blob degree outside 1..3");
  EXPECT_EQ(damaged([](H& d) { d.levels = kMaxWaveletLevels + 1; }), "hierarchy blob level count out of range");
  EXPECT_EQ(damaged([](H& d) { d.chunk = 7; }), "hierarchy blob chunk size out of range");
  EXPECT_EQ(damaged([](H& d) { d.layout[1].chunks[2] += 1; }), "hierarchy blob level layout inconsistent");
  EXPECT_EQ(damaged([](H& d) { d.layout[2].hi[0] = 1 << 30; }), "hierarchy blob level layout inconsistent");
  EXPECT_EQ(damaged([](H& d) { d.coarsest_bytes -= 4; }),
            "hierarchy blob coarsest level size inconsistent with its layout");
  EXPECT_EQ(damaged([](H& d) { d.details_bytes[2] += 4; }), "hierarchy blob details size inconsistent with its layout");
  EXPECT_EQ(damaged([](H& d) { d.details_offset[1] += 4; }), "hierarchy blob section not aligned");
  EXPECT_EQ(damaged([](H& d) { d.details_offset[2] = d.details_offset[1]; }), "hierarchy blob sections overlap");
  EXPECT_EQ(damaged([](H& d) { d.details_offset[2] = d.bytes; }), "hierarchy blob sections overrun it");
  EXPECT_EQ(damaged([](H& d) { d.details_offset[2] = UINT64_MAX - kBlobAlign + 1; }),
            "hierarchy blob sections overrun it");
}

} // namespace
} // namespace waveiso
