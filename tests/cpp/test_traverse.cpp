// The parametric octree traversal (include/waveiso/accel/traverse.h) against its definition:
// the successor rule is [RUL00]'s Table 2, and a walk yields exactly the leaves with the
// isovalue that the ray crosses within [t_min, t_max], in the order it crosses them (a
// brute-force slab test of every leaf as the reference).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "../../src/core/octree.h"
#include "sampled_volume.h"
#include "waveiso/accel/traverse.h"

namespace waveiso {
namespace {

// [RUL00] Table 2 as printed: per current child, the exit plane of each axis (m: the midplane
// tm, 1: the far plane t1) and the child entered across it (8: the ray leaves the parent).
struct TableRow {
  char plane[3];
  int next[3];
};
constexpr TableRow kTable2[8] = {
    {{'m', 'm', 'm'}, {4, 2, 1}}, {{'m', 'm', '1'}, {5, 3, 8}}, {{'m', '1', 'm'}, {6, 8, 3}},
    {{'m', '1', '1'}, {7, 8, 8}}, {{'1', 'm', 'm'}, {8, 6, 5}}, {{'1', 'm', '1'}, {8, 7, 8}},
    {{'1', '1', 'm'}, {8, 8, 7}}, {{'1', '1', '1'}, {8, 8, 8}},
};

// The paper's rule: the child across the plane crossed first (ties: the later axis wins,
// as in its pseudo-code's strict comparisons).
int table_successor(int c, const float (&tm)[3], const float (&t1)[3]) {
  float t[3];
  for (int a = 0; a < 3; ++a) t[a] = kTable2[c].plane[a] == 'm' ? tm[a] : t1[a];
  const int* n = kTable2[c].next;
  if (t[0] < t[1]) return t[0] < t[2] ? n[0] : n[2];
  return t[1] < t[2] ? n[1] : n[2];
}

// Every child and every combination of the six plane parameters drawn from values that cover
// each ordering, ties, infinities and NaN: 8 · 7^6 cases.
TEST(Traverse, NextChildIsTheTableOfRUL00) {
  const float kInf = INFINITY;
  const float values[] = {-kInf, -1.0f, 0.0f, 0.5f, 1.0f, kInf, NAN};
  constexpr int kValues = 7, kCombinations = kValues * kValues * kValues * kValues * kValues * kValues;
  for (int n = 0; n < kCombinations; ++n) {
    float tm[3], t1[3];
    int digits = n;
    for (int a = 0; a < 3; ++a) {
      tm[a] = values[digits % kValues];
      digits /= kValues;
      t1[a] = values[digits % kValues];
      digits /= kValues;
    }
    for (int c = 0; c < 8; ++c) ASSERT_EQ(detail::next_child(c, tm, t1), table_successor(c, tm, t1)) << "child " << c;
  }
}

struct LeafCrossing {
  int leaf[3];
  float enter, exit;
};

// Every leaf whose range holds iso and that the ray o + t·d crosses for t in [t_min, t_max]
// over more than `min_length`, by a slab test of each, in the order of entry.
std::vector<LeafCrossing> brute_force(const OctreeView& tree, Vec3<float> o, Vec3<float> d, float t_min,
                                      float t_max, float iso, float min_length) {
  std::vector<LeafCrossing> out;
  const int level = tree.leaf_level(), side = 1 << level, b = tree.leaf_cells;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        if (!tree.holds(level, i, j, k, iso)) continue;
        const int idx[3] = {i, j, k};
        double enter = t_min, exit = t_max;
        for (int a = 0; a < 3; ++a) {
          const double lo = double(idx[a]) * b, hi = lo + b;
          if (d[a] == 0.0f) {
            if (o[a] < lo || o[a] > hi) enter = INFINITY;
            continue;
          }
          double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          enter = std::max(enter, ta);
          exit = std::min(exit, tb);
        }
        if (exit - enter > min_length) out.push_back({{i, j, k}, float(enter), float(exit)});
      }
  std::sort(out.begin(), out.end(), [](const LeafCrossing& x, const LeafCrossing& y) { return x.enter < y.enter; });
  return out;
}

// Volumes of samples per axis: a cube, and a long thin one whose octree stores only a sliver
// of its cubic domain (accel/octree.h).
class WalkerShape : public ::testing::TestWithParam<std::array<int, 3>> {};

TEST_P(WalkerShape, YieldsTheLeavesTheRayCrossesInOrder) {
  // a shell of an ellipsoid: leaves with the isovalue on all sides of the volume, empty ones between
  const int n[3] = {GetParam()[0], GetParam()[1], GetParam()[2]};
  // (in 37³: centred at (17.3, 18.9, 16.2), radius 12.2)
  const double c[3] = {17.3 / 36 * (n[0] - 1), 18.9 / 36 * (n[1] - 1), 16.2 / 36 * (n[2] - 1)};
  const Volume v = test::sampled(n, {1.0, 1.0, 1.0}, [&](int i, int j, int k) {
    const double x = (i - c[0]) * 37 / n[0], y = (j - c[1]) * 37 / n[1], z = (k - c[2]) * 37 / n[2];
    return x * x + y * y + z * z;
  });
  const float iso = 150.0f;
  const Octree tree = Octree::build(v.grid(), 3, 4);
  const OctreeView view = tree.view();
  ASSERT_GE(view.levels, 3);
  const float size = float(view.domain_cells());
  // Pieces this short are grazing contacts: float and double slab tests may disagree on them.
  const float kMinLength = 1e-3f;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> place(-0.5f * size, 1.5f * size);
  std::uniform_real_distribution<float> inside[3] = {std::uniform_real_distribution<float>(0.0f, float(n[0])),
                                                     std::uniform_real_distribution<float>(0.0f, float(n[1])),
                                                     std::uniform_real_distribution<float>(0.0f, float(n[2]))};
  int rays_with_leaves = 0, clipped_with_leaves = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3<float> o{place(rng), place(rng), place(rng)};
    const Vec3<float> target{inside[0](rng), inside[1](rng), inside[2](rng)}; // rays towards the volume
    Vec3<float> d = target - o;
    if (trial % 5 == 0) d[trial % 3] = 0.0f; // parallel to one axis's planes
    if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f) continue;
    // every third ray clipped to a random piece, as the renderer clips to the box and the cull
    float t_min = 0.0f, t_max = INFINITY;
    if (trial % 3 == 1) {
      const float length = std::sqrt(dot(d, d));
      t_min = std::uniform_real_distribution<float>(0.0f, 0.6f)(rng) * 2.0f * size / length;
      t_max = t_min + std::uniform_real_distribution<float>(0.0f, 0.6f)(rng) * 2.0f * size / length;
    }
    const std::vector<LeafCrossing> expected = brute_force(view, o, d, t_min, t_max, iso, kMinLength);
    std::vector<LeafCrossing> walked;
    OctreeWalker walker(view, o, d, t_min, t_max, iso);
    int leaf[3];
    float enter, exit;
    float last_enter = -INFINITY;
    while (walker.next_leaf(leaf, enter, exit)) {
      ASSERT_GE(enter, last_enter) << "ray " << trial << ": leaves out of order";
      last_enter = enter;
      if (exit - enter > kMinLength) walked.push_back({{leaf[0], leaf[1], leaf[2]}, enter, exit});
    }
    ASSERT_EQ(walked.size(), expected.size()) << "ray " << trial;
    for (std::size_t e = 0; e < walked.size(); ++e) {
      for (int a = 0; a < 3; ++a) ASSERT_EQ(walked[e].leaf[a], expected[e].leaf[a]) << "ray " << trial << " leaf " << e;
      const float tol = 1e-4f * std::max(1.0f, std::fabs(expected[e].exit));
      EXPECT_NEAR(walked[e].enter, expected[e].enter, tol) << "ray " << trial << " leaf " << e;
      EXPECT_NEAR(walked[e].exit, expected[e].exit, tol) << "ray " << trial << " leaf " << e;
    }
    rays_with_leaves += expected.empty() ? 0 : 1;
    clipped_with_leaves += (!expected.empty() && trial % 3 == 1) ? 1 : 0;
  }
  EXPECT_GT(rays_with_leaves, 1200); // most rays meet the shell,
  EXPECT_GT(clipped_with_leaves, 200); // clipped ones too
}

INSTANTIATE_TEST_SUITE_P(Traverse, WalkerShape,
                         ::testing::Values(std::array<int, 3>{37, 37, 37}, std::array<int, 3>{13, 37, 90}));

} // namespace
} // namespace waveiso
