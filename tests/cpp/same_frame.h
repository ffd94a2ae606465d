// Two CPU frames equal bit for bit, for the renderer's paths that may change its speed and
// nothing else: the cell cache, block culling, leaf lists, ray packets, the AVX2 twins.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "../../src/cpu/render.h"
#include "bitwise.h"

namespace waveiso::test {

inline void expect_same_frame(const Frame& a, const Frame& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.depth, b.depth)) << what;
  EXPECT_TRUE(same_bits(a.normal, b.normal)) << what;
  EXPECT_EQ(a.rgba, b.rgba) << what;
  EXPECT_EQ(a.level, b.level) << what;
  EXPECT_EQ(a.hits, b.hits) << what;
}

} // namespace waveiso::test
