// The tile loops' AVX2 twins (src/cpu/cpu_isa.h, render_select.h) render the baseline code's
// frames bit for bit: the default exact method and sampling, every degree, single- and
// multiresolution; the other combinations run the baseline code and say so. On a CPU without
// AVX2 there is nothing to compare, and the test says so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../../src/core/wavelet_hierarchy.h"
#include "../../src/cpu/cpu_isa.h"
#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/render.h"
#include "same_frame.h"
#include "sampled_volume.h"

namespace waveiso {
namespace {

void expect_same_frames(const Frame& base, const Frame& twin, const std::string& what) {
  EXPECT_STREQ(base.cpu_isa, "baseline") << what;
  EXPECT_STREQ(twin.cpu_isa, "avx2") << what;
  EXPECT_GT(base.hits, 200) << what;
  test::expect_same_frame(twin, base, what);
}

Camera oblique_view(const Volume& v, int w, int h) {
  const Vec3<double> c{v.origin().x + 0.5 * (v.size(0) - 1) * v.spacing().x,
                       v.origin().y + 0.5 * (v.size(1) - 1) * v.spacing().y,
                       v.origin().z + 0.5 * (v.size(2) - 1) * v.spacing().z};
  const double r = 1.7 * v.size(0);
  return Camera{{c.x - 0.8 * r, c.y + 1.1 * r, c.z + 0.7 * r}, c, {0, 0, 1}, 32.0, w, h};
}

TEST(CpuIsa, Avx2TwinsRenderTheBaselineFramesBitwise) {
  if (cpu::best_cpu_isa() != cpu::CpuIsa::kAvx2) GTEST_SKIP() << "this CPU or build has no AVX2 twins";
  // a wavy surface with thin features, where most cells hold the isovalue
  const Volume v = test::sampled(26, {1.0, 0.9, 1.2}, [](int i, int j, int k) {
    return std::sin(0.45 * i) * std::cos(0.38 * j) + std::sin(0.31 * k + 0.2 * i);
  });
  const Camera cam = oblique_view(v, 100, 70); // not a multiple of the tile size
  CpuRenderer renderer(2);
  for (int degree = 1; degree <= 3; ++degree) {
    const Octree tree = Octree::build(v.grid(), degree, 4);
    RenderSettings sampling, uncached; // uncached: every ray's cells anew, and no culling
    sampling.method = Method::kSampling;
    uncached.cell_cache = false;
    uncached.cull_block = 0;
    const std::vector<RenderSettings> variants{RenderSettings{}, uncached, sampling};
    for (RenderSettings twin : variants) {
      RenderSettings base = twin;
      base.avx2 = false;
      const std::string what = "degree " + std::to_string(degree) + ", method " + std::to_string(int(twin.method));
      expect_same_frames(renderer.render(v, tree, cam, 0.3f, base), renderer.render(v, tree, cam, 0.3f, twin), what);
    }
  }
}

TEST(CpuIsa, Avx2TwinsRenderTheBaselineMultiresolutionFramesBitwise) {
  if (cpu::best_cpu_isa() != cpu::CpuIsa::kAvx2) GTEST_SKIP() << "this CPU or build has no AVX2 twins";
  const Volume v = test::distance_ball();
  ThreadPool pool(2);
  CpuRenderer renderer(2);
  for (int degree = 1; degree <= 3; ++degree) {
    const WaveletHierarchy h = WaveletHierarchy::build(v, degree, 3, 8);
    LodReconstruction lod(h, v, 4);
    lod.update(test::distance_ball_lod_eye(v), 12.0f, 0.075f, pool);
    const Camera cam = test::distance_ball_lod_camera(v);
    RenderSettings exact, sampling;
    sampling.method = Method::kSampling;
    for (RenderSettings twin : {exact, sampling}) {
      RenderSettings base = twin;
      base.avx2 = false;
      expect_same_frames(renderer.render(lod, cam, 12.0f, base), renderer.render(lod, cam, 12.0f, twin),
                         "multiresolution, degree " + std::to_string(degree) + ", method " +
                             std::to_string(int(twin.method)));
    }
  }
}

TEST(CpuIsa, FramesNameTheInstructionSetTheyRan) {
  const Volume v = test::distance_ball();
  const Octree tree = Octree::build(v.grid(), 1, 4);
  CpuRenderer renderer(1);
  const Camera cam = oblique_view(v, 32, 24);
  RenderSettings base;
  base.avx2 = false;
  EXPECT_STREQ(renderer.render(v, tree, cam, 12.0f, base).cpu_isa, "baseline");
  const char* best = cpu::isa_name(cpu::best_cpu_isa());
  EXPECT_STREQ(renderer.render(v, tree, cam, 12.0f, RenderSettings{}).cpu_isa, best);
  // combinations without a twin run the baseline code whatever the CPU
  RenderSettings sturm, naive;
  sturm.root_finder = RootFinder::kSturm;
  naive.composition = Composition::kNaive;
  EXPECT_STREQ(renderer.render(v, tree, cam, 12.0f, sturm).cpu_isa, "baseline");
  EXPECT_STREQ(renderer.render(v, tree, cam, 12.0f, naive).cpu_isa, "baseline");
}

} // namespace
} // namespace waveiso
