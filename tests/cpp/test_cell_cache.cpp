// The transformed-cell cache (src/cpu/transformed_cell_cache.h) is a memo: frames rendered with
// it are bitwise those rendered without it, whatever the thread count, multiresolution frames
// (cells of several levels in one cache) included, and a cache so small that it evicts all the
// time changes nothing either.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../../src/core/wavelet_hierarchy.h"
#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/render.h"
#include "same_frame.h"
#include "sampled_volume.h"
#include "../../src/cpu/transformed_cell_cache.h"
#include "waveiso/render/pixel.h"

namespace waveiso {
namespace {

using test::expect_same_frame;
struct Scene {
  std::string name;
  Volume volume;
  float iso;
};

using test::sampled;

// A smooth closed surface (r² field), a wavy one with thin features (Marschner–Lobb), and noise,
// where most cells hold the isovalue and many rays cross the same cells.
std::vector<Scene> scenes() {
  std::vector<Scene> out;
  out.push_back({"sphere", sampled(28, {1.0, 1.25, 0.8}, [](int i, int j, int k) {
                   return (i - 13.2) * (i - 13.2) + (j - 14.1) * (j - 14.1) + (k - 12.7) * (k - 12.7);
                 }), 70.0f});
  out.push_back({"marschner-lobb", sampled(33, {1, 1, 1}, [](int i, int j, int k) {
                   const double x = 2.0 * i / 32 - 1, y = 2.0 * j / 32 - 1, z = 2.0 * k / 32 - 1;
                   const double r = std::sqrt(x * x + y * y);
                   const double rho = std::cos(2 * M_PI * 6 * std::cos(M_PI * r / 2));
                   return (1 - std::sin(M_PI * z / 2) + 0.25 * (1 + rho)) / 2.5;
                 }), 0.5f});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  out.push_back({"noise", sampled(14, {1, 1, 1}, [&](int, int, int) { return u(rng); }), 50.0f});
  return out;
}

Camera view_of(const Volume& v, int w, int h) {
  const Vec3<double> c{v.origin().x + 0.5 * (v.size(0) - 1) * v.spacing().x,
                       v.origin().y + 0.5 * (v.size(1) - 1) * v.spacing().y,
                       v.origin().z + 0.5 * (v.size(2) - 1) * v.spacing().z};
  const double r = 1.6 * v.size(0);
  return Camera{{c.x + r, c.y - 1.3 * r, c.z + 0.9 * r}, c, {0, 0, 1}, 30.0, w, h};
}

TEST(CellCache, FramesAreBitwiseTheUncachedOnesOnAnyThreadCount) {
  CpuRenderer one(1), two(2);
  for (const Scene& s : scenes()) {
    const Camera cam = view_of(s.volume, 150, 110); // not a multiple of the tile size
    for (int degree = 1; degree <= 3; ++degree) { // degree 1 is never cached: thread counts only
      const Octree tree = Octree::build(s.volume.grid(), degree, 4);
      for (Composition comp : {Composition::kSB2, Composition::kSB0, Composition::kPF, Composition::kNaive}) {
        RenderSettings plain;
        plain.composition = comp;
        plain.cell_cache = false;
        RenderSettings cached = plain;
        cached.cell_cache = true;
        const Frame ref = one.render(s.volume, tree, cam, s.iso, plain);
        const std::string what = s.name + ", degree " + std::to_string(degree) + ", composition " +
                                 std::to_string(int(comp));
        EXPECT_GT(ref.hits, 300) << what;
        for (CpuRenderer* r : {&one, &two}) {
          for (const RenderSettings* rs : {&plain, &cached}) {
            const Frame f = r->render(s.volume, tree, cam, s.iso, *rs);
            const std::string how = what + (rs->cell_cache ? ", cached, " : ", uncached, ") +
                                    std::to_string(r->threads()) + " threads";
            expect_same_frame(f, ref, how);
          }
        }
      }
    }
  }
}

TEST(CellCache, MultiresolutionFramesAreBitwiseTheUncachedOnes) {
  const Volume v = test::distance_ball();
  ThreadPool pool(2);
  CpuRenderer renderer(2);
  for (int degree : {2, 3}) {
    const WaveletHierarchy h = WaveletHierarchy::build(v, degree, 3, 8);
    LodReconstruction lod(h, v, 4);
    lod.update(test::distance_ball_lod_eye(v), 12.0f, 0.075f, pool);
    const Camera cam = test::distance_ball_lod_camera(v);
    RenderSettings plain, cached;
    plain.cell_cache = false;
    cached.cell_cache = true;
    const Frame ref = renderer.render(lod, cam, 12.0f, plain);
    const Frame f = renderer.render(lod, cam, 12.0f, cached);
    const std::string what = "degree " + std::to_string(degree);
    int coarse = 0;
    for (std::uint8_t l : ref.level) coarse += l != kNoLevel && l > 0;
    EXPECT_GT(coarse, 100) << what << ": the view should render pixels at coarse levels";
    expect_same_frame(f, ref, what);
  }
}

// Every ray of a frame traced in one pass through a 2-entry cache (evicting at nearly every
// cell) and through the renderer's 256-entry one: the same hits, bit for bit, as without.
TEST(CellCache, EvictionChangesNothing) {
  for (const Scene& s : scenes()) {
    const Octree tree = Octree::build(s.volume.grid(), 3, 4);
    SceneView view;
    view.grid = s.volume.grid();
    view.tree = tree.view();
    for (int a = 0; a < 3; ++a) view.cells[a] = cell_count<3>(s.volume.size(a));
    const Camera cam = view_of(s.volume, 160, 120); // several pixels per cell
    const PixelRays rays = make_pixel_rays<3>(make_camera_frame(cam), s.volume.origin(),
                                              {1 / s.volume.spacing().x, 1 / s.volume.spacing().y,
                                               1 / s.volume.spacing().z});
    using Exact = ExactMethod<3, Composition::kSB2, RootFinder::kLR81>;
    const Exact exact{RenderSettings{}.roots};
    cpu::TransformedCellCache<Composition::kSB2, 3, 2> tiny;
    cpu::TransformedCellCache<Composition::kSB2, 3> full;
    const cpu::CachedExactMethod<3, Composition::kSB2, RootFinder::kLR81, 2> with_tiny{exact, &tiny};
    const cpu::CachedExactMethod<3, Composition::kSB2, RootFinder::kLR81> with_full{exact, &full};
    int hits = 0;
    for (int r = 0; r < cam.height; ++r)
      for (int c = 0; c < cam.width; ++c) {
        const Vec3<float> d = rays.cell_direction(rays.world_direction(r, c));
        const float inf = INFINITY;
        const RayHit a = trace_first_hit(view, rays.eye, d, 0.0f, inf, s.iso, exact);
        for (const RayHit& b : {trace_first_hit(view, rays.eye, d, 0.0f, inf, s.iso, with_tiny),
                                trace_first_hit(view, rays.eye, d, 0.0f, inf, s.iso, with_full)}) {
          ASSERT_EQ(a.hit, b.hit) << s.name << " pixel " << r << ", " << c;
          EXPECT_EQ(std::memcmp(&a.t, &b.t, sizeof a.t), 0) << s.name << " pixel " << r << ", " << c;
          EXPECT_EQ(std::memcmp(a.gradient, b.gradient, sizeof a.gradient), 0) << s.name;
          for (int k = 0; k < 3; ++k) EXPECT_EQ(a.cell[k], b.cell[k]) << s.name;
        }
        hits += a.hit ? 1 : 0;
      }
    EXPECT_GT(hits, 100) << s.name;
    // both caches saw the same cells; the tiny one missed more (it evicted), the full one hit
    EXPECT_EQ(tiny.lookups(), full.lookups()) << s.name;
    EXPECT_GT(tiny.misses(), full.misses()) << s.name;
    EXPECT_LT(full.misses(), full.lookups() / 2) << s.name;
  }
}

} // namespace
} // namespace waveiso
