// Ray packets (src/cpu/ray_packet.h) trace eight rays of a block together over its leaf list,
// slab-testing each leaf's cells in the mirrored frame's lexicographic order, where a ray traced
// alone steps through them with LeafCellWalker. Both take every plane's ray parameter as
// MirroredRay::t, so the frames are the same bit for bit: for every degree, composition and root
// finder, with and without the transformed-cell cache, on any thread count. The views include
// rays through cell edges and corners to float precision (an eye on a grid point looking along
// a diagonal), rays parallel to an axis (which packets leave to the rays' own walks), blocks
// across which the mirror mask changes, and packets of fewer than eight rays at the right edge.
// Multiresolution frames: the same, where a packet walks each leaf in its level's cell space and
// merges the parts of a coarse cell per lane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/ray_packet.h"
#include "../../src/cpu/render.h"
#include "waveiso/render/pixel.h"
#include "bitwise.h"
#include "same_frame.h"
#include "sampled_volume.h"

namespace waveiso {
namespace {

using test::expect_same_frame;
using test::sampled;

// Smooth noise: many small blobs, so that rays meet many cells that hold the isovalue and many
// whose range passes but whose polynomial misses; integers, so that faces at the isovalue occur
// (a whole cell face on the surface, where a segment's end decides the hit).
Volume blobs() {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 9);
  std::vector<int> coarse(8 * 8 * 8);
  for (int& x : coarse) x = u(rng);
  return sampled(29, {1.0, 1.2, 0.9}, [&](int i, int j, int k) {
    return coarse[std::size_t((k / 4) * 64 + (j / 4) * 8 + i / 4)] + (i + j + k) % 3;
  });
}
constexpr float kIso = 5.0f;

struct View {
  std::string name;
  Camera camera;
};

std::vector<View> views(const Volume& v) {
  const Vec3<double> o = v.origin(), s = v.spacing();
  const Vec3<double> c{o.x + 14 * s.x, o.y + 14 * s.y, o.z + 14 * s.z}; // a grid point
  return {
      {"outside", Camera{{c.x + 50, c.y - 65, c.z + 45}, c, {0, 0, 1}, 32.0, 150, 110}},
      // from a grid point along the grid's diagonal: the centre ray runs through cell corners
      {"diagonal", Camera{{o.x + 2 * s.x, o.y + 2 * s.y, o.z + 2 * s.z}, {o.x + 3 * s.x, o.y + 3 * s.y, o.z + 3 * s.z},
                          {0, 0, 1}, 60.0, 121, 97}},
      // along -z with the centre column's rays in the plane x = const: parallel components and
      // mirror masks that change across blocks
      {"axis", Camera{{c.x, c.y, c.z + 60}, c, {0, 1, 0}, 40.0, 131, 96}},
      {"inside", Camera{{c.x + 3.5, c.y - 4.0, c.z + 1.0}, {c.x - 9.0, c.y + 8.0, c.z}, {0, 0, 1}, 70.0, 130, 100}},
  };
}

TEST(RayPacket, FramesAreBitwiseThoseOfRaysTracedAlone) {
  CpuRenderer renderer(2);
  const Volume v = blobs();
  for (int degree = 1; degree <= 3; ++degree) {
    const Octree tree = Octree::build(v.grid(), degree, 2);
    for (const View& view : views(v)) {
      for (bool cache : {true, false}) {
        RenderSettings alone;
        alone.packets = false;
        alone.cell_cache = cache;
        RenderSettings packets = alone;
        packets.packets = true;
        packets.packet_min_cell_pixels = 0.0; // every listed block
        const std::string what = view.name + ", degree " + std::to_string(degree) + (cache ? ", cached" : "");
        const Frame ref = renderer.render(v, tree, view.camera, kIso, alone);
        EXPECT_GT(ref.hits, 1000) << what;
        expect_same_frame(renderer.render(v, tree, view.camera, kIso, packets), ref, what);
      }
    }
  }
}

TEST(RayPacket, EveryCompositionAndRootFinderAgrees) {
  CpuRenderer renderer(2);
  const Volume v = blobs();
  const Camera cam = views(v)[0].camera;
  for (int degree : {1, 3}) {
    const Octree tree = Octree::build(v.grid(), degree, 2);
    for (Composition c : {Composition::kNaive, Composition::kPF, Composition::kSB0, Composition::kSB1, Composition::kSB2})
      for (RootFinder f : {RootFinder::kLR81, RootFinder::kMR07, RootFinder::kRegulaFalsi, RootFinder::kSturm})
        for (bool cache : {true, false}) {
        RenderSettings alone;
        alone.composition = c;
        alone.root_finder = f;
        alone.cell_cache = cache;
        alone.packets = false;
        RenderSettings packets = alone;
        packets.packets = true;
        packets.packet_min_cell_pixels = 0.0;
        const std::string what = "degree " + std::to_string(degree) + ", composition " + std::to_string(int(c)) +
                                 ", root finder " + std::to_string(int(f)) + (cache ? ", cached" : "");
        expect_same_frame(renderer.render(v, tree, cam, kIso, packets), renderer.render(v, tree, cam, kIso, alone), what);
      }
  }
}

TEST(RayPacket, LeafSizesAndThreadCounts) {
  const Volume v = blobs();
  const Camera cam = views(v)[0].camera;
  RenderSettings alone;
  alone.packets = false;
  RenderSettings packets;
  ASSERT_TRUE(packets.packets) << "packets are the default";
  packets.packet_min_cell_pixels = 0.0;
  for (int b : {1, 4, 8, 16}) {
    const Octree tree = Octree::build(v.grid(), 1, b);
    CpuRenderer one(1), three(3);
    const Frame ref = one.render(v, tree, cam, kIso, alone);
    const std::string what = "leaves of " + std::to_string(b) + "³ cells";
    expect_same_frame(one.render(v, tree, cam, kIso, packets), ref, what + ", 1 thread");
    expect_same_frame(three.render(v, tree, cam, kIso, packets), ref, what + ", 3 threads");
  }
}

// A multiresolution frame's packets walk each leaf in its level's cell space and merge the parts
// of a coarse cell per lane: the frame is that of rays traced alone. A wavy plane seen at a
// grazing angle, so that near rays hit a finer level than far ones:
// - 48³ seen from -x, its rays along +x: at full resolution, at mixed levels (0 and 1, 1 and 2) and
//   all at level 3, for leaves of 4³ cells (the default: level 3's cells have parts) and of one
//   cell (level-0 leaves are single cells, and every coarser cell has parts);
// - 45³ seen from +x, its rays along -x, so mirrored in x too (levels whose cells do not tile
//   the volume: parts at its far faces), for leaves of 3³ (not a power of two) and of one cell,
//   without the cell cache.
// A wavy plane z = 20 - 2 sin(0.3 x) cos(0.25 y) in an n³ volume.
Volume wavy(int n) {
  return sampled(n, {1, 1, 1}, [](int i, int j, int k) { return k + 2.0 * std::sin(0.3 * i) * std::cos(0.25 * j); });
}

// The wavy plane of 48³ seen from -x, reconstructed at level 3 wherever it is hit (ε = 2.5), with
// octree leaves of `leaf` cells: the scene of the tests that trace single packets.
struct CoarseWavy {
  Volume v = wavy(48);
  Camera cam{{-20, 24, 40}, {40, 24, 18}, {0, 0, 1}, 50.0, 120, 90};
  float iso = 20.0f;
  CpuRenderer renderer{2};
  WaveletHierarchy h = WaveletHierarchy::build(v, 3, 3, 8);
  LodReconstruction lod;
  explicit CoarseWavy(int leaf) : lod(h, v, leaf) { lod.update(cam.eye, iso, 2.5f, renderer.pool()); }
};

TEST(RayPacket, MultiresolutionFramesAreTheRaysAlone) {
  struct Case {
    float epsilon;
    int finest, coarsest; // the levels that hold more than 500 hits each
  };
  struct Scene {
    Volume volume;
    Camera camera;
    std::vector<int> leaves;
    std::vector<Case> cases;
    bool cell_cache;
  };
  const Scene scenes[] = {
      {wavy(48), Camera{{-20, 24, 40}, {40, 24, 18}, {0, 0, 1}, 50.0, 120, 90}, {4, 1},
       {{0.0f, 0, 0}, {0.125f, 0, 1}, {0.25f, 1, 2}, {2.5f, 3, 3}}, true},
      {wavy(45), Camera{{66, 22, 40}, {6, 22, 18}, {0, 0, 1}, 50.0, 120, 90}, {3, 1}, {{0.1f, 0, 1}, {2.5f, 3, 3}},
       false},
  };
  const float iso = 20.0f;
  CpuRenderer renderer(2);
  for (const Scene& scene : scenes) {
    RenderSettings alone;
    alone.packets = false;
    alone.cell_cache = scene.cell_cache;
    RenderSettings packets = alone;
    packets.packets = true;
    packets.packet_min_cell_pixels = 0.0; // every block
    for (int degree = 1; degree <= 3; ++degree) {
      const WaveletHierarchy h = WaveletHierarchy::build(scene.volume, degree, 3, 8);
      for (const int leaf : scene.leaves) {
        LodReconstruction lod(h, scene.volume, leaf);
        for (const Case& c : scene.cases) {
          lod.update(scene.camera.eye, iso, c.epsilon, renderer.pool());
          const Frame ref = renderer.render(lod, scene.camera, iso, alone);
          int at_level[4] = {0, 0, 0, 0};
          for (std::uint8_t l : ref.level)
            if (l != kNoLevel) ++at_level[l];
          const std::string what = std::to_string(scene.volume.size(0)) + "³, degree " + std::to_string(degree) +
                                   ", leaves of " + std::to_string(leaf) + ", epsilon " + std::to_string(c.epsilon);
          EXPECT_GT(at_level[c.finest], 500) << what;
          EXPECT_GT(at_level[c.coarsest], 500) << what;
          expect_same_frame(renderer.render(lod, scene.camera, iso, packets), ref, what);
        }
      }
    }
  }
}

// A ray whose direction has a component so small that its 1 / d overflows in a coarse level's
// cell space (scaled by 2^-l) but not in level 0's is served by the block's list, and parallel
// to that axis where the coarse level walks it (MirroredRay::parallel): the packet leaves it to
// its own walk, and every lane's hit is the ray's traced alone, bit for bit.
TEST(RayPacket, RaysParallelOnlyInACoarseLevelGoAlone) {
  const CoarseWavy c(4);
  const Volume& v = c.v;
  const Camera& cam = c.cam;
  const float iso = c.iso;
  const LodSceneView scene = c.lod.view();
  ASSERT_EQ(scene.levels, 4);
  const Vec3<double> inv{1.0, 1.0, 1.0};
  const CameraFrame frame = make_camera_frame(cam);
  const PixelRays rays = make_pixel_rays<3>(frame, v.origin(), inv);
  // the block right of the image's centre column: every ray's y component is < 0, and lane 0's
  // ray, next to the centre, stays inside the block's cone with its y made tiny
  const int r0 = 56, c0 = 60;
  LeafList list;
  const BlockSpan span = block_leaves(scene.level[0].tree, frame, rays.eye, inv, iso, r0, r0 + 8, c0, c0 + 8, list);
  ASSERT_TRUE(span.any());
  cpu::RayPacket p;
  p.o = rays.eye;
  for (int l = 0; l < cpu::kPacketLanes; ++l) p.d[l] = rays.cell_direction(rays.world_direction(r0, c0 + l));
  const int odd = 0;
  p.d[odd].y = std::copysign(1e-38f, p.d[odd].y); // a normal float, whose 1 / d is finite; 2^-3 of it is not
  const float size = float(scene.level[0].tree.domain_cells());
  ASSERT_TRUE(list.serves(MirroredRay(p.o, p.d[odd], size)));
  ASSERT_TRUE(MirroredRay(0.125f * p.o, 0.125f * p.d[odd], size / 8).parallel);
  const ExactMethod<3, Composition::kSB2, RootFinder::kLR81> method{};
  cpu::trace_packet(scene, list, span.t_start, span.t_end, iso, method, p);
  int hits = 0;
  for (int l = 0; l < cpu::kPacketLanes; ++l) {
    const RayHit alone = trace_first_hit(scene, p.o, p.d[l], span.t_start, span.t_end, iso, method, &list);
    const std::string lane = "lane " + std::to_string(l);
    ASSERT_EQ(p.hit[l].hit, alone.hit) << lane;
    if (!alone.hit) continue;
    ++hits;
    EXPECT_EQ(p.hit[l].level, 3) << lane;
    EXPECT_EQ(test::bits(p.hit[l].t), test::bits(alone.t)) << lane;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(p.hit[l].cell[a], alone.cell[a]) << lane;
      EXPECT_EQ(test::bits(p.hit[l].gradient[a]), test::bits(alone.gradient[a])) << lane;
    }
  }
  EXPECT_TRUE(p.hit[odd].hit);
  EXPECT_EQ(hits, cpu::kPacketLanes);
}

// Where a packet's last ray goes on alone (kAloneLanes) inside a coarse cell, the part of that
// cell it walked with the packet goes with it, as LodRay's pending piece. Over every packet of a
// frame at level 3 with leaves of one cell, such hand-overs occur, and every lane's hit is the
// ray's traced alone, bit for bit.
TEST(RayPacket, LastRaysGoOnAloneWithTheirOpenPiece) {
  const CoarseWavy c(1); // cells of 8³ leaves
  const Volume& v = c.v;
  const Camera& cam = c.cam;
  const float iso = c.iso;
  const LodSceneView scene = c.lod.view();
  const Vec3<double> inv{1.0, 1.0, 1.0};
  const CameraFrame frame = make_camera_frame(cam);
  const PixelRays rays = make_pixel_rays<3>(frame, v.origin(), inv);
  const ExactMethod<3, Composition::kSB2, RootFinder::kLR81> method{};
  static_assert(120 % cpu::kPacketLanes == 0);
  int handed_over = 0, hits = 0;
  for (int r0 = 0; r0 < cam.height; r0 += 8) {
    const int r1 = std::min(r0 + 8, cam.height);
    for (int c0 = 0; c0 < cam.width; c0 += cpu::kPacketLanes) {
      LeafList list;
      const BlockSpan span =
          block_leaves(scene.level[0].tree, frame, rays.eye, inv, iso, r0, r1, c0, c0 + cpu::kPacketLanes, list);
      if (!span.any()) continue;
      for (int r = r0; r < r1; ++r) {
        cpu::RayPacket p;
        p.o = rays.eye;
        for (int l = 0; l < cpu::kPacketLanes; ++l) p.d[l] = rays.cell_direction(rays.world_direction(r, c0 + l));
        cpu::trace_packet(scene, list, span.t_start, span.t_end, iso, method, p);
        handed_over += p.handed_over;
        for (int l = 0; l < cpu::kPacketLanes; ++l) {
          const RayHit alone = trace_first_hit(scene, p.o, p.d[l], span.t_start, span.t_end, iso, method, &list);
          const std::string pixel = "pixel " + std::to_string(r) + ", " + std::to_string(c0 + l);
          ASSERT_EQ(p.hit[l].hit, alone.hit) << pixel;
          if (!alone.hit) continue;
          ++hits;
          EXPECT_EQ(p.hit[l].level, 3) << pixel;
          EXPECT_EQ(test::bits(p.hit[l].t), test::bits(alone.t)) << pixel;
          for (int a = 0; a < 3; ++a)
            EXPECT_EQ(test::bits(p.hit[l].gradient[a]), test::bits(alone.gradient[a])) << pixel;
        }
      }
    }
  }
  EXPECT_GT(hits, 2000);
  EXPECT_GT(handed_over, 0);
}

// With the default threshold, blocks near the eye trace packets and blocks far from it do not:
// a view down a long volume has both, and the frame is still that of rays traced alone.
TEST(RayPacket, BlocksChooseByTheirCellsSizeOnScreen) {
  const Volume v = blobs();
  const Vec3<double> o = v.origin(), s = v.spacing();
  const Camera cam{{o.x + 14 * s.x, o.y - 2 * s.y, o.z + 16 * s.z}, {o.x + 14 * s.x, o.y + 28 * s.y, o.z + 12 * s.z},
                   {0, 0, 1}, 90.0, 96, 72}; // cells of about 11 px at t = 3, 1.1 at t = 30
  const CameraFrame frame = make_camera_frame(cam);
  const Vec3<double> inv{1 / s.x, 1 / s.y, 1 / s.z};
  const double near = cpu::cell_pixels(frame, inv, 3.0), far = cpu::cell_pixels(frame, inv, 30.0);
  const double threshold = RenderSettings{}.packet_min_cell_pixels;
  ASSERT_GT(near, threshold);
  ASSERT_LT(far, threshold);
  CpuRenderer renderer(2);
  const Octree tree = Octree::build(v.grid(), 1, 2);
  RenderSettings alone;
  alone.packets = false;
  expect_same_frame(renderer.render(v, tree, cam, kIso, RenderSettings{}), renderer.render(v, tree, cam, kIso, alone),
                    "default threshold");
}

TEST(RayPacket, CellPixelsFollowDistanceAndSpacing) {
  const Camera cam{{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 90.0, 200, 100}; // a pixel: 2 t / 100 wide
  const CameraFrame frame = make_camera_frame(cam);
  EXPECT_NEAR(cpu::cell_pixels(frame, {1.0, 1.0, 1.0}, 10.0), 5.0, 1e-9);
  EXPECT_NEAR(cpu::cell_pixels(frame, {1.0, 2.0, 0.5}, 10.0), 2.5, 1e-9); // the smallest spacing
  EXPECT_EQ(cpu::cell_pixels(frame, {1.0, 1.0, 1.0}, 0.0), std::numeric_limits<double>::infinity());
}

// The lane masks' bits (movmskps on x86) are lane l's comparison in bit l, for every mask.
TEST(RayPacket, LaneMasksAsBits) {
  for (unsigned want = 0; want < (1u << cpu::kPacketLanes); ++want) {
    float a[cpu::kPacketLanes], b[cpu::kPacketLanes];
    for (int l = 0; l < cpu::kPacketLanes; ++l) {
      a[l] = float(l) - 3.5f;
      b[l] = (want >> l & 1u) != 0 ? a[l] + 1.0f : (l % 2 == 0 ? a[l] : a[l] - 1.0f); // a tie is not below
    }
    const unsigned got = cpu::packet::less_bits(cpu::packet::load(a), cpu::packet::load(b));
    unsigned expected = 0;
    for (int l = 0; l < cpu::kPacketLanes; ++l) expected |= (a[l] < b[l] ? 1u : 0u) << l;
    ASSERT_EQ(expected, want);
    EXPECT_EQ(got, want);
  }
}

} // namespace
} // namespace waveiso
