// A hit's gradient (render/ray_hit.h detail::hit_gradient) is evaluate_with_gradient of the cell
// gathered from the grid, bit for bit, whichever form the compiler took (the host's vector form
// for degrees 2 and 3), on every cell of a random volume including the edge-padded ones, at
// random points and on the cells' faces, with exact zeros (coefficients equal to the isovalue).
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "bitwise.h"
#include "sampled_volume.h"
#include "waveiso/render/trace.h"

namespace waveiso {
namespace {

using test::bits;

template <int D>
void expect_scalar_gradients() {
  std::mt19937 rng(40 + D);
  std::uniform_int_distribution<int> level(0, 6);
  const Volume v = test::sampled(9, {1.0, 0.7, 1.3}, [&](int, int, int) { return 10.0 * level(rng) - 31.0; });
  std::uniform_real_distribution<float> coordinate(0.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 4);
  int compared = 0;
  for (const float iso : {-1.0f, 9.0f, 0.37f}) // 9 = a sample value: exact zeros in the cell
    for (int ck = 0; ck < cell_count<D>(9); ++ck)
      for (int cj = 0; cj < cell_count<D>(9); ++cj)
        for (int ci = 0; ci < cell_count<D>(9); ++ci)
          for (int trial = 0; trial < 6; ++trial) {
            const int c[3] = {ci, cj, ck};
            float u[3];
            for (float& x : u) { // faces as often as interior points
              const int kind = pick(rng);
              x = kind == 0 ? 0.0f : kind == 1 ? 1.0f : coordinate(rng);
            }
            float got[3];
            detail::hit_gradient<D>(v.grid(), c, iso, u, got);
            const auto want = evaluate_with_gradient(gather_cell<D, float>(v.grid(), ci, cj, ck, iso), u[0], u[1], u[2]);
            for (int a = 0; a < 3; ++a)
              ASSERT_EQ(bits(got[a]), bits(want.gradient[a]))
                  << "degree " << D << ", cell " << ci << " " << cj << " " << ck << ", axis " << a << ": " << got[a]
                  << " vs " << want.gradient[a];
            ++compared;
          }
  EXPECT_EQ(compared, 3 * 6 * cell_count<D>(9) * cell_count<D>(9) * cell_count<D>(9));
}

TEST(HitGradient, TriLinearIsTheGatheredCellsGradientBitwise) { expect_scalar_gradients<1>(); }
TEST(HitGradient, TriQuadraticIsTheGatheredCellsGradientBitwise) { expect_scalar_gradients<2>(); }
TEST(HitGradient, TriCubicIsTheGatheredCellsGradientBitwise) { expect_scalar_gradients<3>(); }

} // namespace
} // namespace waveiso
