// Screen-block culling (include/waveiso/accel/ray_cone.h) is conservative: every leaf that a
// block's rays walk into lies inside the block's ConeSpan, a block with no leaf in its cone has
// only rays that meet none, and so the renderer's frames are bitwise those without culling, for
// single- and multiresolution scenes, exact and sampling methods, and an eye inside the volume;
// with the rays' leaves from their block's list (accel/leaf_list.h), and for single-resolution
// scenes also walked.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "../../src/core/wavelet_hierarchy.h"
#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/render.h"
#include "same_frame.h"
#include "sampled_volume.h"
#include "waveiso/accel/ray_cone.h"
#include "waveiso/render/pixel.h"

namespace waveiso {
namespace {

using test::sampled;

// A small ball off-centre in an anisotropic grid: most of the screen sees the box but no leaf
// with the isovalue, the case culling is for.
Volume small_ball() {
  return sampled(40, {1.0, 1.25, 0.8}, [](int i, int j, int k) {
    return (i - 12.2) * (i - 12.2) + (j - 25.1) * (j - 25.1) + (k - 19.7) * (k - 19.7);
  });
}
constexpr float kBallIso = 30.0f;

Vec3<double> centre(const Volume& v) {
  return {v.origin().x + 0.5 * (v.size(0) - 1) * v.spacing().x, v.origin().y + 0.5 * (v.size(1) - 1) * v.spacing().y,
          v.origin().z + 0.5 * (v.size(2) - 1) * v.spacing().z};
}

// From outside (the Table 3 direction), from an eye inside the volume looking across it, and
// from far away through a telephoto lens, where the rays' float positions are off by more than
// the slack of a near eye (an ulp of 3·10^4 cells is 2·10^-3).
std::vector<std::pair<std::string, Camera>> cameras(const Volume& v) {
  const Vec3<double> c = centre(v);
  const double r = 1.6 * v.size(0);
  const Vec3<double> far{c.x + 2.1e4, c.y - 1.9e4, c.z + 1.2e4};
  return {{"outside", Camera{{c.x + r, c.y - 1.3 * r, c.z + 0.9 * r}, c, {0, 0, 1}, 30.0, 150, 110}},
          {"inside", Camera{{c.x + 6.0, c.y - 9.0, c.z + 2.0}, {c.x - 9.0, c.y + 8.0, c.z}, {0, 0, 1}, 70.0, 130, 100}},
          {"far", Camera{far, c, {0, 0, 1}, 0.1, 150, 110}}};
}

using test::expect_same_frame;

// The multiresolution view of these tests: from outside the ball, at mixed levels.
constexpr float kLodIso = 12.0f;
Vec3<double> lod_eye(const Volume& v) { return centre(v) + Vec3<double>{-64.0, -4.0, 7.0}; }
Camera lod_camera(const Volume& v) { return {lod_eye(v), centre(v), {0, 0, 1}, 35.0, 120, 90}; }

TEST(RayCone, FramesAreBitwiseTheUnculledOnes) {
  CpuRenderer renderer(2);
  const Volume v = small_ball();
  for (const auto& [name, cam] : cameras(v)) {
    for (int degree = 1; degree <= 3; ++degree) {
      const Octree tree = Octree::build(v.grid(), degree, 4);
      for (Method m : {Method::kExact, Method::kSampling}) {
        RenderSettings plain;
        plain.method = m;
        plain.cull_block = 0;
        const Frame ref = renderer.render(v, tree, cam, kBallIso, plain);
        const std::string what = name + ", degree " + std::to_string(degree) +
                                 (m == Method::kExact ? ", exact" : ", sampling");
        EXPECT_GT(ref.hits, 200) << what;
        for (int block : {1, 4, 8, 16})
          for (bool lists : {true, false}) { // the rays' leaves from the block's list, or walked
            RenderSettings culled = plain;
            culled.cull_block = block;
            culled.leaf_lists = lists;
            expect_same_frame(renderer.render(v, tree, cam, kBallIso, culled), ref,
                              what + ", blocks of " + std::to_string(block) + (lists ? ", listed" : ", walked"));
          }
      }
    }
  }
}

TEST(RayCone, MultiresolutionFramesAreBitwiseTheUnculledOnes) {
  const Volume v = test::distance_ball();
  ThreadPool pool(2);
  CpuRenderer renderer(2);
  for (int degree : {1, 3}) {
    const WaveletHierarchy h = WaveletHierarchy::build(v, degree, 3, 8);
    LodReconstruction lod(h, v, 4);
    lod.update(lod_eye(v), kLodIso, 0.075f, pool);
    const Camera cam = lod_camera(v);
    for (Method m : {Method::kExact, Method::kSampling}) {
      RenderSettings plain;
      plain.method = m;
      plain.cull_block = 0;
      RenderSettings culled = plain;
      culled.cull_block = RenderSettings{}.cull_block;
      const Frame ref = renderer.render(lod, cam, kLodIso, plain);
      const std::string what = "degree " + std::to_string(degree) + (m == Method::kExact ? ", exact" : ", sampling");
      EXPECT_GT(ref.hits, 500) << what;
      bool coarse = false;
      for (std::uint8_t l : ref.level) coarse |= l != kNoLevel && l > 0;
      EXPECT_TRUE(coarse) << what << ": the view should render some pixels at a coarse level";
      expect_same_frame(renderer.render(lod, cam, kLodIso, culled), ref, what);
    }
  }
}

// The property the frames rest on, ray by ray: for each 8×8 block, every leaf the per-ray walk
// yields (from t = 0 on, unbounded) lies inside the span handed to the block's rays; a block
// whose cone holds no leaf has rays that yield none. Both kinds of block occur.
TEST(RayCone, SpanHoldsEveryLeafTheBlocksRaysWalkInto) {
  const Volume v = small_ball();
  const Octree tree = Octree::build(v.grid(), 3, 2);
  const OctreeView view = tree.view(); // the walker keeps a pointer to it
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  const double cell = std::max({v.spacing().x, v.spacing().y, v.spacing().z});
  for (const auto& [name, cam] : cameras(v)) {
    const CameraFrame frame = make_camera_frame(cam);
    const PixelRays rays = make_pixel_rays<3>(frame, v.origin(), inv);
    int empty = 0, full = 0;
    for (int r0 = 0; r0 < cam.height; r0 += 8)
      for (int c0 = 0; c0 < cam.width; c0 += 8) {
        const int r1 = std::min(r0 + 8, cam.height), c1 = std::min(c0 + 8, cam.width);
        const ConeSpan span = cone_leaf_span(view, make_tile_cone(frame, rays.eye, inv, r0, r1, c0, c1), kBallIso);
        (span.any ? full : empty) += 1;
        for (int r = r0; r < r1; ++r)
          for (int c = c0; c < c1; ++c) {
            OctreeWalker walk(view, rays.eye, rays.cell_direction(rays.world_direction(r, c)), 0.0f, INFINITY,
                              kBallIso);
            int leaf[3];
            float enter, exit;
            while (walk.next_leaf(leaf, enter, exit)) {
              const std::string where = name + " pixel " + std::to_string(r) + ", " + std::to_string(c);
              ASSERT_TRUE(span.any) << where << ": a leaf in a block culled as empty";
              EXPECT_GE(enter, span.ray_start(cell)) << where;
              EXPECT_LE(exit, span.ray_end(cell)) << where;
            }
          }
      }
    EXPECT_GT(empty, 10) << name;
    EXPECT_GT(full, 10) << name;
  }
}

// The CUDA backend's culling, its kernels' bodies run on the host: a span per thread block of
// tile_x × tile_y pixels by block_span (src/cuda/render_kernel.cuh: cull_blocks), then each
// pixel traced by `method` within its block's span or, in a block without one, a miss
// (render_pixels). `culled` and `narrowed` count the blocks without a span and those whose span
// starts beyond the eye.
template <int D, class Scene, class M>
Frame cuda_culled_frame(const Scene& scene, const Camera& cam, Vec3<double> origin, Vec3<double> inv, float iso,
                        int tile_x, int tile_y, const M& method, int& culled, int& narrowed) {
  const PixelRays rays = make_pixel_rays<D>(make_camera_frame(cam), origin, inv);
  Frame f = make_frame(cam.width, cam.height);
  const int grid_x = (cam.width + tile_x - 1) / tile_x, grid_y = (cam.height + tile_y - 1) / tile_y;
  for (int b = 0; b < grid_x * grid_y; ++b) {
    const int r0 = (b / grid_x) * tile_y, c0 = (b % grid_x) * tile_x;
    const int r1 = std::min(r0 + tile_y, cam.height), c1 = std::min(c0 + tile_x, cam.width);
    const BlockSpan span = block_span(octree_of(scene), rays.camera, rays.eye, rays.inv_spacing, iso, r0, r1, c0, c1);
    culled += span.any() ? 0 : 1;
    narrowed += span.any() && span.t_start > 0.0f ? 1 : 0;
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c) {
        const Vec3<double> dw = rays.world_direction(r, c);
        RayHit h{};
        if (span.any())
          h = trace_first_hit(scene, rays.eye, rays.cell_direction(dw), span.t_start, span.t_end, iso, method);
        const PixelValue p = pixel_value(h, dw, rays.inv_spacing, RenderSettings{}.material);
        const std::size_t px = std::size_t(r) * cam.width + c;
        f.depth[px] = p.depth;
        for (int k = 0; k < 3; ++k) f.normal[3 * px + k] = p.normal[k];
        for (int k = 0; k < 4; ++k) f.rgba[4 * px + k] = p.rgba[k];
        f.level[px] = h.hit ? std::uint8_t(h.level) : kNoLevel;
        f.hits += h.hit ? 1 : 0;
      }
  }
  return f;
}

// The renderer's cell method for `s` (exact SB2 + LR81, or sampling), as a CUDA kernel gets it.
template <int D, class Body>
void with_method(const RenderSettings& s, Vec3<double> spacing, Body&& body) {
  if (s.method == Method::kSampling)
    body(SamplingMethod<D>{sampling_step_t(s, spacing), s.sampling_bisections});
  else
    body(ExactMethod<D, Composition::kSB2, RootFinder::kLR81>{s.roots});
}

const int kThreadBlocks[][2] = {{8, 8}, {32, 4}, {16, 2}, {1, 32}, {64, 16}};
constexpr int kCudaDefaultBlock = 8; // CudaRenderer::kDefaultBlockX and Y

template <int D, class Scene>
void expect_cuda_culling_matches(const Scene& scene, const Frame& ref, const Camera& cam, const Volume& v, float iso,
                                 const RenderSettings& s, const std::string& what) {
  ASSERT_GT(ref.hits, 100) << what;
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  for (const auto& [x, y] : kThreadBlocks) {
    const std::string where = what + ", blocks of " + std::to_string(x) + "x" + std::to_string(y);
    int culled = 0, narrowed = 0;
    with_method<D>(s, v.spacing(), [&](const auto& method) {
      expect_same_frame(cuda_culled_frame<D>(scene, cam, v.origin(), inv, iso, x, y, method, culled, narrowed), ref,
                        where);
    });
    EXPECT_GT(culled + narrowed, 0) << where << ": culling did nothing";
    if (x == kCudaDefaultBlock && y == kCudaDefaultBlock) { // both kinds at the default shape
      EXPECT_GT(culled, 0) << where << ": no block culled";
      EXPECT_GT(narrowed, 0) << where << ": no span narrowed";
    }
  }
}

// Thread blocks of every shape the renderer accepts cull to the CPU's unculled frames, bit for
// bit, single- and multiresolution, exact and sampling: the default 8×8, wide, tall and
// edge-straddling ones.
TEST(RayCone, CudaThreadBlocksCullToTheUnculledFrames) {
  CpuRenderer renderer(2);
  const Volume v = small_ball();
  for (const auto& [name, cam] : cameras(v))
    for (Method m : {Method::kExact, Method::kSampling}) {
      RenderSettings plain;
      plain.cull_block = 0;
      plain.method = m;
      const std::string what = name + (m == Method::kExact ? ", exact" : ", sampling");
      for (int degree : {1, 3}) {
        const Octree tree = Octree::build(v.grid(), degree, 4);
        SceneView scene;
        scene.grid = v.grid();
        scene.tree = tree.view();
        const Frame ref = renderer.render(v, tree, cam, kBallIso, plain);
        for (int a = 0; a < 3; ++a) scene.cells[a] = degree == 1 ? cell_count<1>(v.size(a)) : cell_count<3>(v.size(a));
        if (degree == 1)
          expect_cuda_culling_matches<1>(scene, ref, cam, v, kBallIso, plain, what + ", degree 1");
        else
          expect_cuda_culling_matches<3>(scene, ref, cam, v, kBallIso, plain, what + ", degree 3");
      }
    }
  const Volume ball = test::distance_ball();
  ThreadPool pool(2);
  const WaveletHierarchy h = WaveletHierarchy::build(ball, 3, 3, 8);
  LodReconstruction lod(h, ball, 4);
  lod.update(lod_eye(ball), kLodIso, 0.075f, pool);
  const Camera cam = lod_camera(ball);
  for (Method m : {Method::kExact, Method::kSampling}) {
    RenderSettings plain;
    plain.cull_block = 0;
    plain.method = m;
    expect_cuda_culling_matches<3>(lod.view(), renderer.render(lod, cam, kLodIso, plain), cam, ball, kLodIso, plain,
                                   m == Method::kExact ? "multiresolution, exact" : "multiresolution, sampling");
  }
}

TEST(RayCone, BlockSizeMustDivideTheTile) {
  const Volume v = small_ball();
  const Octree tree = Octree::build(v.grid(), 1, 4);
  CpuRenderer renderer(1);
  for (int bad : {-1, 3, 32}) {
    RenderSettings s;
    s.cull_block = bad;
    EXPECT_THROW(renderer.render(v, tree, cameras(v)[0].second, kBallIso, s), std::invalid_argument) << bad;
  }
}

// Looking away from the volume, no cone reaches it; the eye inside a leaf with the isovalue
// gives t_near = 0.
TEST(RayCone, EmptyAndEnclosingCones) {
  const Volume v = small_ball();
  const Octree tree = Octree::build(v.grid(), 3, 4);
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  const Vec3<double> c = centre(v);
  const Vec3<double> eye{c.x + 100, c.y, c.z};
  const CameraFrame away = make_camera_frame(Camera{eye, {eye.x + 10, eye.y, eye.z}, {0, 0, 1}, 60.0, 64, 64});
  const PixelRays rays = make_pixel_rays<3>(away, v.origin(), inv);
  EXPECT_FALSE(cone_leaf_span(tree.view(), make_tile_cone(away, rays.eye, inv, 0, 64, 0, 64), kBallIso).any);

  // the eye on the ball's surface (world point of sample (12.2 + sqrt(30), 25.1, 19.7))
  const Vec3<double> on{v.origin().x + (12.2 + std::sqrt(30.0)) * v.spacing().x, v.origin().y + 25.1 * v.spacing().y,
                        v.origin().z + 19.7 * v.spacing().z};
  const CameraFrame at = make_camera_frame(Camera{on, c, {0, 0, 1}, 60.0, 64, 64});
  const PixelRays at_rays = make_pixel_rays<3>(at, v.origin(), inv);
  const ConeSpan span = cone_leaf_span(tree.view(), make_tile_cone(at, at_rays.eye, inv, 0, 64, 0, 64), kBallIso);
  ASSERT_TRUE(span.any);
  EXPECT_EQ(span.t_near, 0.0);
  EXPECT_GT(span.t_far, 0.0);
}

} // namespace
} // namespace waveiso
