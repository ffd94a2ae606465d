// The vector SB2 composition of the cell cache (src/cpu/compose_sb2_simd.h) is the scalar one
// (poly/compose.h compose_transformed<kSB2>) computed lane by lane: the same bits in every
// coefficient, but for the sign of an exact zero (see the header), on random cells and segments
// and on the segments a renderer produces at cell faces (coordinates 0 and 1, points, axis-parallel
// pieces) with cells holding exact zeros.
#include <gtest/gtest.h>

#include <random>

#include "../../src/cpu/compose_sb2_simd.h"
#include "bitwise.h"

#ifdef WAVEISO_HAVE_SIMD_SB2

namespace waveiso {
namespace {

using test::bits;

template <int D>
void expect_same_as_scalar(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coefficient(-100.0f, 100.0f), coordinate(0.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 5);
  int compared = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    ScaledBernsteinCell<D, float> cell;
    for (auto& plane : cell.c)
      for (auto& row : plane)
        for (float& c : row) c = pick(rng) == 0 ? 0.0f : coefficient(rng);
    CellSegment<float> seg;
    for (int a = 0; a < 3; ++a) {
      // faces, a point and axis-parallel pieces as often as interior coordinates
      const int kind = pick(rng);
      seg.u0[a] = kind == 0 ? 0.0f : kind == 1 ? 1.0f : coordinate(rng);
      const int exit_kind = pick(rng); // a ray leaves a cell through a face: 0 or 1 on one axis
      seg.u1[a] = kind == 2   ? seg.u0[a]
                  : kind == 3 ? 1.0f - seg.u0[a]
                  : exit_kind == 0 ? 0.0f
                  : exit_kind == 1 ? 1.0f
                                   : coordinate(rng);
    }
    const Bernstein<3 * D, float> want = compose_transformed<Composition::kSB2, D>(cell, seg, 0.0f);
    const Bernstein<3 * D, float> got = cpu::compose_sb2_simd<D>(cpu::lane_cell(cell), seg);
    for (int m = 0; m <= 3 * D; ++m) {
      if (want[m] == 0.0f) EXPECT_EQ(got[m], 0.0f) << "trial " << trial << " coefficient " << m;
      else EXPECT_EQ(bits(got[m]), bits(want[m])) << "trial " << trial << " coefficient " << m
                                                 << ": " << got[m] << " vs " << want[m];
      ++compared;
    }
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_EQ(compared, 20000 * (3 * D + 1));
}

TEST(ComposeSB2Simd, TriQuadraticIsTheScalarCompositionBitwise) { expect_same_as_scalar<2>(11); }
TEST(ComposeSB2Simd, TriCubicIsTheScalarCompositionBitwise) { expect_same_as_scalar<3>(12); }

} // namespace
} // namespace waveiso

#else

TEST(ComposeSB2Simd, NotCompiledIn) { GTEST_SKIP() << "this compiler has no __builtin_shufflevector: the scalar composition serves"; }

#endif
