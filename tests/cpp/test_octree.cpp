// The min/max octree (src/core/octree.h, accel/octree.h): it stores the nodes over the volume's
// cells only, level by level, and every stored node's range bounds the field over its region
// (the B-spline's values at random points of each leaf's cells, evaluated in double; each inner
// node the union of its stored children).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "../../src/core/bernstein_range.h"
#include "../../src/core/octree.h"
#include "sampled_volume.h"
#include "waveiso/scene/grid.h"
#include "waveiso/spline/cell.h"

namespace waveiso {
namespace {

template <int D>
void expect_ranges_bound_the_field(const Volume& v, int b) {
  const Octree tree = Octree::build(v.grid(), D, b);
  const OctreeView t = tree.view();
  const CoefficientGrid g = v.grid();
  int cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = cell_count<D>(v.size(a));
  ASSERT_EQ(t.levels, octree_levels_for(cells, b));
  std::int64_t count = 0;
  for (int l = 0; l < t.levels; ++l) {
    const int node_cells = b << (t.levels - 1 - l);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(t.level_nodes(l, a), (cells[a] + node_cells - 1) / node_cells) << "level " << l;
    EXPECT_EQ(t.level_offset[l], count);
    count += t.level_size(l);
  }
  EXPECT_EQ(t.node_count(), count);
  EXPECT_EQ(tree.memory_bytes(), std::size_t(count) * sizeof(MinMax));

  for (int l = 0; l + 1 < t.levels; ++l)
    for (int k = 0; k < t.level_nodes(l, 2); ++k)
      for (int j = 0; j < t.level_nodes(l, 1); ++j)
        for (int i = 0; i < t.level_nodes(l, 0); ++i) {
          MinMax want{INFINITY, -INFINITY};
          for (int c = 0; c < 8; ++c) {
            const int q[3] = {2 * i + (c & 1), 2 * j + (c >> 1 & 1), 2 * k + (c >> 2)};
            if (!t.in_grid(l + 1, q[0], q[1], q[2])) continue;
            want.lo = std::min(want.lo, t.node(l + 1, q[0], q[1], q[2]).lo);
            want.hi = std::max(want.hi, t.node(l + 1, q[0], q[1], q[2]).hi);
          }
          ASSERT_EQ(t.node(l, i, j, k).lo, want.lo) << "level " << l << " node " << i << "," << j << "," << k;
          ASSERT_EQ(t.node(l, i, j, k).hi, want.hi) << "level " << l << " node " << i << "," << j << "," << k;
        }
  // Beyond the stored grid, a node of the cubic domain holds nothing.
  const int leaf = t.leaf_level();
  EXPECT_FALSE(t.holds(leaf, t.leaves[0], 0, 0, t.node(leaf, 0, 0, 0).lo));

  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < cells[2]; ++k)
    for (int j = 0; j < cells[1]; ++j)
      for (int i = 0; i < cells[0]; ++i) {
        const MinMax r = t.node(leaf, i / b, j / b, k / b);
        const BSplineCell<D, double> cell = gather_cell<D, double>(g, i, j, k);
        for (int s = 0; s < 4; ++s) {
          const double f = evaluate(cell, u(rng), u(rng), u(rng));
          ASSERT_TRUE(r.lo <= f && f <= r.hi) << "cell " << i << "," << j << "," << k << ": " << f << " outside ["
                                              << r.lo << ", " << r.hi << "]";
        }
      }
}

// Shapes in samples per axis: a cube whose leaves fill a power of two, one that does not, and
// long thin volumes along each axis.
class OctreeShape : public ::testing::TestWithParam<std::tuple<std::array<int, 3>, int>> {};

TEST_P(OctreeShape, StoresTheNodesOverTheCellsAndTheirRanges) {
  const auto& [shape, b] = GetParam();
  const int n[3] = {shape[0], shape[1], shape[2]};
  const Volume v = test::sampled(n, {1.0, 1.0, 1.0}, [](int i, int j, int k) {
    return std::sin(0.7 * i) * std::cos(0.45 * j) + 0.3 * std::sin(0.9 * k + 0.2 * i);
  });
  expect_ranges_bound_the_field<1>(v, b);
  expect_ranges_bound_the_field<2>(v, b);
  expect_ranges_bound_the_field<3>(v, b);
}

INSTANTIATE_TEST_SUITE_P(Octree, OctreeShape,
                         ::testing::Values(std::tuple{std::array<int, 3>{17, 17, 17}, 2},
                                           std::tuple{std::array<int, 3>{23, 19, 30}, 2},
                                           std::tuple{std::array<int, 3>{5, 4, 200}, 2},
                                           std::tuple{std::array<int, 3>{150, 6, 3}, 3},
                                           std::tuple{std::array<int, 3>{4, 90, 7}, 1}));

// A rod of 3 x 3 x 4096 samples: its cubic domain has 2048³ leaves of 2³ cells, which a dense
// octree would store in 78 GB; stored over its cells, the octree is a few thousand nodes.
TEST(Octree, ALongThinVolumeCostsMemoryInProportionToItsCells) {
  const int n[3] = {3, 3, 4096};
  const Volume v = test::sampled(n, {1.0, 1.0, 1.0}, [](int, int, int k) { return double(k % 97); });
  const Octree tree = Octree::build(v.grid(), 3, 2);
  EXPECT_EQ(tree.view().levels, 12);
  EXPECT_LT(tree.memory_bytes(), 2 * 2048 * sizeof(MinMax) + 12 * sizeof(MinMax));
}

TEST(Octree, ATreeOfAnotherVolumeDoesNotFit) {
  const Volume v = test::sampled(20, {1.0, 1.0, 1.0}, [](int i, int, int) { return double(i); });
  const Volume w = test::sampled({20, 20, 24}, {1.0, 1.0, 1.0}, [](int i, int, int) { return double(i); });
  const Octree tree = Octree::build(v.grid(), 3, 2);
  EXPECT_NO_THROW(tree.check_fits(v.grid().n));
  try {
    tree.check_fits(w.grid().n);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "octree of 10x10x10 leaves, the volume needs 10x10x12 (octree built for another volume?)");
  }
}

// Whether a cell's own test in the renderer lets it through for `iso` (render/exact_method.h: the
// coefficients less iso, gathered in float, then the B-spline and the (scaled) Bernstein ranges
// of ExactMethod and the transformed-cell cache; the Bernstein range of the power-form methods).
template <int D>
bool cell_test_passes(const CoefficientGrid& g, const int (&c)[3], float iso) {
  const BSplineCell<D, float> cell = gather_cell<D, float>(g, c[0], c[1], c[2], iso);
  return may_contain(cell, 0.0f) && (may_contain(to_scaled_bernstein(cell), 0.0f) || may_contain(to_bernstein(cell), 0.0f));
}

// A node's range must hold every isovalue that a cell test of its would pass, else the octree
// skips a cell that a frame without it renders. The range comes from the float transform of the
// coefficients and the test from that of the coefficients less iso, which round differently:
// without bernstein_range's widening, isovalues a few ulps outside the range passed here.
// Isovalues are walked ulp by ulp across each end of every cell's range, on smooth values and on
// a checkerboard of large ones.
template <int D>
void expect_ranges_hold_what_the_cell_test_passes(const Volume& v, const std::string& what) {
  const CoefficientGrid g = v.grid();
  int cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = cell_count<D>(v.size(a));
  int passed_outside = 0, passed = 0;
  for (int k = 0; k < cells[2]; ++k)
    for (int j = 0; j < cells[1]; ++j)
      for (int i = 0; i < cells[0]; ++i) {
        const int c[3] = {i, j, k};
        const MinMax r = bernstein_range<D>(g, c, c);
        for (float end : {r.lo, r.hi}) {
          float iso = end;
          for (int step = 0; step < 160; ++step) iso = std::nextafter(iso, end == r.lo ? -INFINITY : INFINITY);
          for (int step = 0; step < 320; ++step, iso = std::nextafter(iso, end == r.lo ? INFINITY : -INFINITY)) {
            if (!cell_test_passes<D>(g, c, iso)) continue;
            ++passed;
            if (!r.contains(iso) && ++passed_outside <= 3)
              ADD_FAILURE() << what << ", degree " << D << ", cell " << i << "," << j << "," << k << ": iso "
                            << iso << " passes the cell test outside the range [" << r.lo << ", " << r.hi << "]";
          }
        }
      }
  EXPECT_GT(passed, 1000) << what << ": the walks should cross the ends of the ranges";
  EXPECT_EQ(passed_outside, 0) << what;
}

TEST(Octree, RangesHoldEveryIsovalueTheCellTestPasses) {
  const Volume smooth = test::sampled(9, {1.0, 1.0, 1.0}, [](int i, int j, int k) {
    return 100.0 + 37.3 * std::sin(0.7 * i) * std::cos(0.45 * j) + 11.1 * std::sin(0.3 * k + 0.2 * i);
  });
  const Volume checker = test::sampled(9, {1.0, 1.0, 1.0}, [](int i, int j, int k) {
    return (i + j + k) % 2 ? 1234.567 : 987.654 + 0.01 * i;
  });
  for (const auto& [v, what] : {std::pair<const Volume*, const char*>{&smooth, "smooth"}, {&checker, "checkerboard"}}) {
    expect_ranges_hold_what_the_cell_test_passes<1>(*v, what);
    expect_ranges_hold_what_the_cell_test_passes<2>(*v, what);
    expect_ranges_hold_what_the_cell_test_passes<3>(*v, what);
  }
}

// 16 levels of b-cell leaves span 2^15·b cells; a wider volume has no octree, and one built for
// another volume must say so rather than lay out a 17th level past level_offset's end.
TEST(Octree, AVolumeWiderThanAnyOctreeIsRefused) {
  int cells[3] = {(1 << 15) * 2, 5, 5};
  OctreeView view;
  EXPECT_EQ(octree_levels_for(cells, 2), kMaxOctreeLevels);
  EXPECT_NO_THROW(lay_out_octree(view, cells, 2, kMaxOctreeLevels));
  cells[0] += 1;
  EXPECT_EQ(octree_levels_for(cells, 2), kMaxOctreeLevels + 1);
  EXPECT_THROW(lay_out_octree(view, cells, 2, octree_levels_for(cells, 2)), std::invalid_argument);

  const Volume v = test::sampled(20, {1.0, 1.0, 1.0}, [](int i, int, int) { return double(i); });
  const Octree tree = Octree::build(v.grid(), 3, 2);
  const int samples[3] = {(1 << 16) + 100, 20, 20};
  try {
    tree.check_fits(samples);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "volume too large for the octree: it needs more than 16 levels of 2-cell leaves");
  }
}

} // namespace
} // namespace waveiso
