// A block's leaf list (include/waveiso/accel/leaf_list.h) stands in for its rays' own octree
// walks: every ray it serves meets, from the list, exactly the leaves of positive length that
// its OctreeWalker yields, in the same order and with the same [enter, exit] bit for bit (on
// the host, from the lanes that test several entries at once). Rays it
// does not serve (another mirror mask, a zero direction component) and blocks it cannot hold
// fall back to the walk. The renderer's frames with lists are checked against those without
// (per-ray walks, no culling) in test_ray_cone.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../../src/core/octree.h"
#include "bitwise.h"
#include "sampled_volume.h"
#include "waveiso/accel/leaf_list.h"
#include "waveiso/render/pixel.h"

namespace waveiso {
namespace {

struct Leaf {
  int index[3], depth;
  float enter, exit;
};

bool same(const Leaf& a, const Leaf& b) {
  return std::memcmp(a.index, b.index, sizeof a.index) == 0 && a.depth == b.depth &&
         test::bits(a.enter) == test::bits(b.enter) && test::bits(a.exit) == test::bits(b.exit);
}

// A listed walk one entry at a time: the reference of the walker's lanes.
struct OneAtATime {
  ListedLeafWalker walker;
  bool next_leaf(int (&leaf)[3], float& enter, float& exit, int& depth) {
    return walker.next_leaf_one_at_a_time(leaf, enter, exit, depth);
  }
};

template <class Walker>
std::vector<Leaf> leaves_of(Walker& w, bool positive_only) {
  std::vector<Leaf> out;
  Leaf l;
  while (w.next_leaf(l.index, l.enter, l.exit, l.depth))
    if (!positive_only || l.enter < l.exit) out.push_back(l);
  return out;
}

// Noise in [0, 1]: leaves with the isovalue 0.5 nearly everywhere, so that cones list many.
Volume noise(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> s(std::size_t(n) * n * n);
  for (float& x : s) x = u(rng);
  return Volume::from_samples(s.data(), n, n, n, {1.0, 1.3, 0.7}, {-2.0, 1.0, 0.5});
}

// The listed walk of `ray` over [t_min, t_max], the lanes' against one entry at a time.
void expect_lanes_as_one_at_a_time(const LeafList& list, const MirroredRay& ray, float t_min, float t_max,
                                   const std::string& where) {
  ListedLeafWalker lanes(list, ray, t_min, t_max);
  OneAtATime single{ListedLeafWalker(list, ray, t_min, t_max)};
  const std::vector<Leaf> a = leaves_of(lanes, false), b = leaves_of(single, false);
  ASSERT_EQ(a.size(), b.size()) << where;
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same(a[i], b[i])) << where << ", leaf " << i;
}

// What check_blocks met: rays the lists served and rays they did not; served lists that end
// within a set of lanes (ListedLeafWalker tests LeafList::kLanes entries at once) and served
// lists longer than one set.
struct Tally {
  long served = 0, unserved = 0, partial_lanes = 0, several_lanes = 0;
};

// Every ray of every block of `cam`, walked both ways.
void check_blocks(const Volume& v, const Octree& tree, int degree, const Camera& cam, float iso, int block,
                  const std::string& what, Tally& tally) {
  const OctreeView view = tree.view(); // the walkers keep pointers to it
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  const CameraFrame frame = make_camera_frame(cam);
  const PixelRays rays = degree == 2 ? make_pixel_rays<2>(frame, v.origin(), inv) : make_pixel_rays<3>(frame, v.origin(), inv);
  LeafList list;
  for (int r0 = 0; r0 < cam.height; r0 += block)
    for (int c0 = 0; c0 < cam.width; c0 += block) {
      const int r1 = std::min(r0 + block, cam.height), c1 = std::min(c0 + block, cam.width);
      const BlockSpan span = block_leaves(view, frame, rays.eye, inv, iso, r0, r1, c0, c1, list);
      const BlockSpan plain = block_span(view, frame, rays.eye, inv, iso, r0, r1, c0, c1);
      ASSERT_EQ(test::bits(span.t_start), test::bits(plain.t_start)) << what;
      ASSERT_EQ(test::bits(span.t_end), test::bits(plain.t_end)) << what;
      if (!span.any()) continue;
      bool served_any = false;
      for (int r = r0; r < r1; ++r)
        for (int c = c0; c < c1; ++c) {
          const Vec3<float> d = rays.cell_direction(rays.world_direction(r, c));
          const MirroredRay ray(rays.eye, d, float(view.domain_cells()));
          if (!list.serves(ray)) {
            ++tally.unserved;
            continue;
          }
          ++tally.served;
          served_any = true;
          OctreeWalker walk(view, rays.eye, d, span.t_start, span.t_end, iso);
          ListedLeafWalker listed(list, ray, span.t_start, span.t_end);
          const std::vector<Leaf> a = leaves_of(walk, true), b = leaves_of(listed, false);
          const std::string where = what + ", pixel " + std::to_string(r) + ", " + std::to_string(c);
          ASSERT_EQ(a.size(), b.size()) << where;
          for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same(a[i], b[i])) << where << ", leaf " << i;
          // the ends a clip can give: -0 (an eye on a clip plane, looking back), infinities, NaN
          const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
          for (const auto& [lo, hi] : {std::pair{span.t_start, span.t_end}, std::pair{-0.0f, inf},
                                       std::pair{-inf, span.t_end}, std::pair{-0.0f, nan}, std::pair{nan, inf}})
            expect_lanes_as_one_at_a_time(list, ray, lo, hi, where + ", t in [" + std::to_string(lo) + ", " +
                                                                 std::to_string(hi) + "]");
        }
      if (served_any) {
        tally.partial_lanes += list.count % LeafList::kLanes != 0 ? 1 : 0;
        tally.several_lanes += list.count > LeafList::kLanes ? 1 : 0;
      }
    }
}

Vec3<double> centre(const Volume& v) {
  Vec3<double> c;
  for (int a = 0; a < 3; ++a) c[a] = v.origin()[a] + 0.5 * (v.size(a) - 1) * v.spacing()[a];
  return c;
}

// A noise volume's octree (b = 2, tri-cubic) seen by a camera at `offset` from its centre, with
// what block_leaves takes.
struct ListScene {
  Volume volume;
  Octree tree;
  OctreeView view;
  Vec3<double> inv;
  Camera camera;
  CameraFrame frame;
  PixelRays rays;

  ListScene(int n, std::uint32_t seed, Vec3<double> offset, int width, int height)
      : volume(noise(n, seed)), tree(Octree::build(volume.grid(), 3, 2)), view(tree.view()),
        inv{1 / volume.spacing().x, 1 / volume.spacing().y, 1 / volume.spacing().z},
        camera{centre(volume) + offset, centre(volume), {0, 0, 1}, 30.0, width, height},
        frame(make_camera_frame(camera)), rays(make_pixel_rays<3>(frame, volume.origin(), inv)) {}
};

// From each of the eight octants (every mirror mask), and from inside looking across.
TEST(LeafList, ServedRaysMeetTheWalkersLeavesBitwise) {
  const Volume v = noise(24, 7);
  for (int degree : {2, 3}) {
    const Octree tree = Octree::build(v.grid(), degree, 2);
    const Vec3<double> c = centre(v);
    Tally tally;
    for (int octant = 0; octant < 8; ++octant) {
      const Vec3<double> dir{octant & 1 ? 1.0 : -1.0, octant & 2 ? 1.3 : -1.3, octant & 4 ? 0.9 : -0.9};
      const Camera cam{c + 60.0 * normalize(dir), c, {0, 0, 1}, 30.0, 64, 48};
      check_blocks(v, tree, degree, cam, 0.5f, 8, "octant " + std::to_string(octant), tally);
    }
    const Camera inside{c + Vec3<double>{3.0, -2.0, 1.0}, c + Vec3<double>{-9.0, 8.0, 0.5}, {0, 0, 1}, 70.0, 64, 48};
    check_blocks(v, tree, degree, inside, 0.5f, 8, "inside", tally);
    EXPECT_GT(tally.served, 4 * tally.unserved) << "degree " << degree << ": most rays should be served by their lists";
    EXPECT_GT(tally.partial_lanes, 0) << "degree " << degree << ": no list ended within a set of lanes";
    EXPECT_GT(tally.several_lanes, 0) << "degree " << degree << ": no list filled more than one set of lanes";
  }
}

// Blocks across which a direction component changes sign (the view straight down an axis splits
// the screen there) serve only the rays of their cone's mask; the others walk.
TEST(LeafList, RaysOfAnotherMaskAreNotServed) {
  const Volume v = noise(24, 11);
  const Octree tree = Octree::build(v.grid(), 3, 2);
  const Vec3<double> c = centre(v);
  const Camera cam{c + Vec3<double>{0.0, -60.0, 0.0}, c, {0, 0, 1}, 30.0, 60, 44};
  Tally tally;
  check_blocks(v, tree, 3, cam, 0.5f, 16, "down y", tally);
  EXPECT_GT(tally.served, 0);
  EXPECT_GT(tally.unserved, 0);
}

// A cone with more leaves than a list holds marks it incomplete (its rays walk), and its span is
// still block_span's.
TEST(LeafList, OverflowingBlockIsMarkedIncomplete) {
  const ListScene s(64, 3, {150.0, -190.0, 130.0}, 64, 64);
  LeafList list;
  const BlockSpan span = block_leaves(s.view, s.frame, s.rays.eye, s.inv, 0.5f, 0, 64, 0, 64, list);
  EXPECT_FALSE(list.complete);
  EXPECT_EQ(list.count, LeafList::kCapacity);
  const BlockSpan plain = block_span(s.view, s.frame, s.rays.eye, s.inv, 0.5f, 0, 64, 0, 64);
  EXPECT_EQ(test::bits(span.t_start), test::bits(plain.t_start));
  EXPECT_EQ(test::bits(span.t_end), test::bits(plain.t_end));
  const MirroredRay ray(s.rays.eye, s.rays.cell_direction(s.rays.world_direction(32, 32)), float(s.view.domain_cells()));
  EXPECT_FALSE(list.serves(ray));
}

// A ray with a zero direction component, of either sign, is the walker's: the list's box test
// has no form for it (a -0 would give every box the interval [+inf, -inf], a silent miss).
TEST(LeafList, ParallelRayIsNotServed) {
  for (float zero : {0.0f, -0.0f}) {
    const MirroredRay ray({1.0f, 2.0f, 3.0f}, {zero, 0.6f, -0.8f}, 16.0f);
    EXPECT_TRUE(ray.parallel) << "d.x = " << zero;
    EXPECT_FALSE(ray.moves(0)) << "d.x = " << zero;
    LeafList list;
    list.mask = ray.mask;
    EXPECT_FALSE(list.serves(ray)) << "d.x = " << zero;
  }
}

// Rays no camera makes (a NaN origin component, an infinite direction component, which rounds
// 1 / d to 0 and is not counted as parallel): the lanes still give what one entry at a time
// does, and never an unused entry of the last lanes.
TEST(LeafList, LanesMatchOneAtATimeForNonFiniteRays) {
  const ListScene s(24, 5, {60.0, -78.0, 54.0}, 64, 48);
  // a block of one pixel whose list fills more than one set of lanes and ends within one
  LeafList list;
  int row = 0, col = 24;
  for (; row < s.camera.height; ++row) {
    block_leaves(s.view, s.frame, s.rays.eye, s.inv, 0.5f, row, row + 1, col, col + 1, list);
    if (list.complete && list.count > LeafList::kLanes && list.count % LeafList::kLanes != 0) break;
  }
  ASSERT_LT(row, s.camera.height) << "no pixel of column " << col << " has such a list";
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const Vec3<float> d = s.rays.cell_direction(s.rays.world_direction(row, col));
  for (int a = 0; a < 3; ++a) {
    Vec3<float> o = s.rays.eye, dd = d;
    o[a] = nan;
    const MirroredRay nan_origin(o, d, float(s.view.domain_cells()));
    dd[a] = dd[a] < 0 ? -inf : inf;
    const MirroredRay inf_direction(s.rays.eye, dd, float(s.view.domain_cells()));
    for (const MirroredRay* ray : {&nan_origin, &inf_direction})
      for (const auto& [lo, hi] : {std::pair{0.0f, inf}, std::pair{-inf, inf}}) {
        const std::string where = "axis " + std::to_string(a) + (ray == &nan_origin ? ", NaN origin" : ", inf direction");
        expect_lanes_as_one_at_a_time(list, *ray, lo, hi, where);
        ListedLeafWalker lanes(list, *ray, lo, hi);
        for (const Leaf& l : leaves_of(lanes, false)) {
          bool listed = false;
          for (int e = 0; e < list.count; ++e)
            listed = listed || (list.leaf[0][e] == l.index[0] && list.leaf[1][e] == l.index[1] &&
                                list.leaf[2][e] == l.index[2] && list.depth[e] == l.depth);
          EXPECT_TRUE(listed) << where << ": a leaf not in the list";
        }
      }
  }
}

} // namespace
} // namespace waveiso
