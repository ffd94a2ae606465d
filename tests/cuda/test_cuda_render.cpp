// The CUDA renderer against the CPU renderer on the same scenes, for every degree, composition,
// root finder and the sampling method; frame buffers and thread-block shapes; and the input
// checks and device status, which run on every machine. Tests that need a device skip (with
// the reason cuda_status() gives) where there is none.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "../../src/cuda/cuda_backend.h"
#include "../../src/cuda/frame_agreement.h"
#include "test_scenes.h"

namespace waveiso {
namespace {

class Cuda : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cuda_status().available) GTEST_SKIP() << "CUDA backend not available: " << cuda_status().reason;
  }
};

// The compositions with kernels in this build (all, or SB2 alone: CudaStatus::all_compositions).
std::vector<Composition> compositions() {
  if (!cuda_status().all_compositions) return {Composition::kSB2};
  return {Composition::kNaive, Composition::kPF, Composition::kSB0, Composition::kSB1, Composition::kSB2};
}

std::string config_name(int degree, const RenderSettings& s) {
  if (s.method == Method::kSampling) return "degree " + std::to_string(degree) + " sampling";
  return "degree " + std::to_string(degree) + " composition " + std::to_string(int(s.composition)) +
         " finder " + std::to_string(int(s.root_finder));
}

// Tolerances: the backends differ in rounding only. A depth tolerance of 1e-3 world units is a
// hundred times the root finders' accuracy (1e-5 of a cell) and twice the sampling method's
// final bracket (0.5 voxel / 2^10); MR07, which stalls near double roots (roots/mr07.h), gets
// 1e-2 as against the analytic sphere in tests/cpp/test_render.cpp. Outliers of each kind
// (tangent rays) may make up 0.1 % of the hits, or 4 pixels. Measured stand-in for nvcc's
// rounding: the CPU renderer built with -mfma -ffp-contract=fast against the default build on
// these scenes, all 63 configurations: no hit-or-miss difference, depth within 4.9e-4
// (sampling) and 3.1e-4 (exact), normals within 0.05 degrees, colours within 1 level.
FrameAgreementLimits limits_for(const RenderSettings& s) {
  FrameAgreementLimits l;
  l.depth_tol = (s.method == Method::kExact && s.root_finder == RootFinder::kMR07) ? 1e-2 : 1e-3;
  return l;
}

void expect_agreement(CudaRenderer& gpu, CpuRenderer& cpu, const test::Scene& scene, int degree,
                      const RenderSettings& s) {
  const Octree tree = Octree::build(scene.volume.grid(), degree, Octree::kDefaultLeafCells);
  const Frame ref = cpu.render(scene.volume, tree, scene.camera, scene.iso, s);
  const Frame got = gpu.render(scene.volume, tree, scene.camera, scene.iso, s);
  ASSERT_EQ(got.width, ref.width);
  ASSERT_EQ(got.height, ref.height);
  ASSERT_EQ(got.depth.size(), ref.depth.size());
  const FrameAgreement a = compare_frames(ref, got, limits_for(s));
  EXPECT_EQ(a.problem(limits_for(s)), "") << scene.name << ", " << config_name(degree, s);
  EXPECT_GT(a.hits_ref, a.pixels / 20) << scene.name << ": the scene should show its surface";
  std::int64_t finite = 0;
  for (float d : got.depth) finite += std::isfinite(d);
  EXPECT_EQ(got.hits, finite) << "the kernel's hit count";
  EXPECT_EQ(got.rays, a.pixels);
}

// The scenes of CullingLeavesFramesBitwiseUnchanged; the last has the eye inside the sphere.
std::vector<test::Scene> culling_scenes() {
  test::Scene inside = test::sphere_scene(3, 64, 48);
  inside.camera.eye = {8.0, 22.0, 9.0};
  std::vector<test::Scene> out;
  out.push_back(test::marschner_lobb_scene(41, 97, 61));
  out.push_back(test::sphere_scene(2, 80, 60));
  out.push_back(std::move(inside));
  return out;
}

// ---- on every machine -----------------------------------------------------------------------

// The device tests' premises about the CPU's frames, checked where there is no device too: each
// of their scenes shows its surface (expect_agreement wants a twentieth of the pixels hit, the
// culling test any hit), so that a first GPU run can fail only on the device's frames.
TEST(CudaScenes, TheCpuFramesShowTheSurface) {
  CpuRenderer cpu(0);
  const auto hits = [&](const test::Scene& scene, int degree, int leaf_cells, const RenderSettings& s) {
    const Octree tree = Octree::build(scene.volume.grid(), degree, leaf_cells);
    return cpu.render(scene.volume, tree, scene.camera, scene.iso, s).hits;
  };
  const std::optional<test::Scene> bucky = test::bucky_scene(320, 240);
  if (!bucky && std::getenv("WAVEISO_REQUIRE_SHARED_DATA")) ADD_FAILURE() << "no Bucky in " << test::shared_data_dir();
  const std::vector<Composition> all = {Composition::kNaive, Composition::kPF, Composition::kSB0, Composition::kSB1,
                                        Composition::kSB2};
  const test::Scene ml = test::marschner_lobb_scene(41, 96, 72);
  for (int d = 1; d <= 3; ++d) {
    for (const RenderSettings& s : test::configurations(all))
      for (const test::Scene& scene : {test::sphere_scene(d, 64, 48), ml})
        EXPECT_GT(hits(scene, d, Octree::kDefaultLeafCells, s), 64 * 48 / 20) << scene.name << ", " << config_name(d, s);
    RenderSettings sampling;
    sampling.method = Method::kSampling;
    if (bucky) {
      for (const RenderSettings& s : {RenderSettings{}, sampling})
        EXPECT_GT(hits(*bucky, d, Octree::kDefaultLeafCells, s), 320 * 240 / 20) << config_name(d, s);
    }
    for (const test::Scene& scene : culling_scenes())
      for (const RenderSettings& s : {RenderSettings{}, sampling})
        EXPECT_GT(hits(scene, d, 4, s), 0) << scene.name << ", " << config_name(d, s);
  }
}

TEST(CudaStatus, SaysWhyItIsUnavailable) {
  const CudaStatus& s = cuda_status();
  EXPECT_TRUE(s.compiled); // this suite is built only with CUDA
  EXPECT_EQ(&s, &cuda_status()) << "probed once";
  if (s.available) {
    EXPECT_EQ(s.reason, "");
    EXPECT_NE(s.device.find("compute capability"), std::string::npos) << s.device;
    return;
  }
  const bool known = s.reason.rfind("no CUDA driver", 0) == 0 || s.reason.rfind("no CUDA device", 0) == 0 ||
                     s.reason.rfind("CUDA driver too old", 0) == 0 || s.reason.rfind("no usable CUDA device", 0) == 0;
  EXPECT_TRUE(known) << s.reason;
  EXPECT_EQ(s.reason.find('\n'), std::string::npos) << "one line";
  const test::Scene scene = test::sphere_scene(3, 16, 12);
  const Octree tree = Octree::build(scene.volume.grid(), 3, 4);
  CudaRenderer r;
  try {
    r.render(scene.volume, tree, scene.camera, scene.iso, {});
    ADD_FAILURE() << "rendered without a device";
  } catch (const BackendUnavailable& e) {
    EXPECT_EQ(std::string(e.what()), "CUDA backend not available: " + s.reason);
  }
  EXPECT_THROW(r.upload(scene.volume, tree), BackendUnavailable);
}

// Bad input is an std::invalid_argument naming the problem, checked before any device work.
TEST(CudaInputs, BadInputIsAnErrorBeforeAnyDeviceWork) {
  const test::Scene scene = test::sphere_scene(3, 16, 12);
  const Octree tree = Octree::build(scene.volume.grid(), 3, 4);
  CudaRenderer r;
  const auto message = [&](const Camera& cam, float iso, const RenderSettings& s, const Octree& t) {
    try {
      r.render(scene.volume, t, cam, iso, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    } catch (const BackendUnavailable&) {
      return std::string("(reached the device)");
    }
    return std::string("(rendered)");
  };
  const Camera good = scene.camera;
  Camera same = good;
  same.target = same.eye;
  EXPECT_EQ(message(same, scene.iso, {}, tree), "eye and target coincide");
  Camera fov = good;
  fov.fov_y_degrees = 180;
  EXPECT_EQ(message(fov, scene.iso, {}, tree), "fov_y must be in (0, 180) degrees");
  Camera big = good;
  big.width = kMaxImageSide + 1;
  EXPECT_EQ(message(big, scene.iso, {}, tree), "image size 16385x12 exceeds 16384 pixels per side");
  EXPECT_EQ(message(good, NAN, {}, tree), "isovalue is not finite");
  RenderSettings step;
  step.sampling_step = 0.0f;
  EXPECT_EQ(message(good, scene.iso, step, tree), "sampling step must be finite and > 0");
  // an octree of a smaller volume does not cover this one
  const test::Scene small = test::marschner_lobb_scene(9, 8, 8);
  const Octree other = Octree::build(small.volume.grid(), 3, 2);
  EXPECT_EQ(message(good, scene.iso, {}, other),
            "octree of 4x4x4 leaves, the volume needs 16x16x16 (octree built for another volume?)");

  EXPECT_THROW(r.set_block(0, 32), std::invalid_argument);
  EXPECT_THROW(r.set_block(5, 5), std::invalid_argument);  // not whole warps
  EXPECT_THROW(r.set_block(64, 32), std::invalid_argument); // over 1024 threads
  r.set_block(32, 2);
  EXPECT_EQ(r.block_x(), 32);
  EXPECT_EQ(r.block_y(), 2);
}

// ---- on a device ----------------------------------------------------------------------------

// Every composition with kernels times every root finder, and the sampling method, at one degree.
void expect_every_configuration_agrees(CudaRenderer& gpu, CpuRenderer& cpu, const test::Scene& scene,
                                       int degree) {
  for (const RenderSettings& s : test::configurations(compositions())) expect_agreement(gpu, cpu, scene, degree, s);
}

TEST_F(Cuda, EveryConfigurationMatchesTheCpuOnASphere) {
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  for (int d = 1; d <= 3; ++d) expect_every_configuration_agrees(gpu, cpu, test::sphere_scene(d, 64, 48), d);
}

TEST_F(Cuda, EveryConfigurationMatchesTheCpuOnMarschnerLobb) {
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  const test::Scene scene = test::marschner_lobb_scene(41, 96, 72);
  for (int d = 1; d <= 3; ++d) expect_every_configuration_agrees(gpu, cpu, scene, d);
}

TEST_F(Cuda, BuckyMatchesTheCpu) {
  const std::optional<test::Scene> scene = test::bucky_scene(320, 240);
  if (!scene) {
    if (std::getenv("WAVEISO_REQUIRE_SHARED_DATA")) FAIL() << "shared data not found in " << test::shared_data_dir();
    GTEST_SKIP() << "bucky_32x32x32_uint8.raw not found in " << test::shared_data_dir();
  }
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  for (int d = 1; d <= 3; ++d) {
    expect_agreement(gpu, cpu, *scene, d, RenderSettings{});
    RenderSettings s;
    s.method = Method::kSampling;
    expect_agreement(gpu, cpu, *scene, d, s);
  }
}

TEST_F(Cuda, ACompositionWithoutKernelsIsUnavailable) {
  if (cuda_status().all_compositions) GTEST_SKIP() << "every composition has kernels in this build";
  const test::Scene scene = test::sphere_scene(3, 16, 12);
  const Octree tree = Octree::build(scene.volume.grid(), 3, 4);
  RenderSettings s;
  s.composition = Composition::kPF;
  CudaRenderer gpu;
  EXPECT_THROW(gpu.render(scene.volume, tree, scene.camera, scene.iso, s), BackendUnavailable);
}

TEST_F(Cuda, TheEyeMayBeInsideTheVolume) {
  test::Scene scene = test::sphere_scene(3, 64, 48);
  scene.camera.eye = {8.0, 22.0, 9.0}; // inside the sphere, which is inside the box
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  expect_agreement(gpu, cpu, scene, 3, RenderSettings{});
}

// Every pixel is its own thread: the block shape and the order of frames sizes change nothing.
// A block of more threads than the kernel's registers allow is refused by name.
TEST_F(Cuda, BlockShapesAndBufferReuseGiveTheSameFrame) {
  const test::Scene scene = test::marschner_lobb_scene(41, 97, 61); // sizes no block divides
  const Octree tree = Octree::build(scene.volume.grid(), 3, 4);
  CudaRenderer gpu;
  const CudaScene on_device = gpu.upload(scene.volume, tree);
  EXPECT_EQ(on_device.degree(), 3);
  EXPECT_GT(on_device.bytes(), scene.volume.memory_bytes() + tree.memory_bytes());
  const Frame first = gpu.render(on_device, scene.camera, scene.iso, {});
  Camera large = scene.camera;
  large.width = 211;
  large.height = 150;
  const Frame bigger = gpu.render(on_device, large, scene.iso, {}); // grows the buffers
  EXPECT_EQ(bigger.width, 211);
  const int shapes[][2] = {{8, 8}, {16, 8}, {32, 4}, {16, 16}, {1, 32}, {32, 1}, {32, 32}};
  for (const auto& [x, y] : shapes) {
    gpu.set_block(x, y);
    CudaTimings t;
    Frame f;
    try {
      f = gpu.render(on_device, scene.camera, scene.iso, {}, &t);
    } catch (const std::invalid_argument& e) { // 1024 threads of the degree-3 kernel's 168+ registers
      EXPECT_EQ(x * y, 1024) << e.what();
      EXPECT_NE(std::string(e.what()).find("threads per block"), std::string::npos) << e.what();
      continue;
    }
    EXPECT_EQ(f.depth, first.depth) << x << "x" << y;
    EXPECT_EQ(f.normal, first.normal) << x << "x" << y;
    EXPECT_EQ(f.rgba, first.rgba) << x << "x" << y;
    EXPECT_EQ(f.hits, first.hits);
    EXPECT_GT(t.kernel_ms, 0.0);
    EXPECT_GE(f.render_ms, t.kernel_ms);
  }
}

// Screen-block culling (one cone walk per thread block, cull_blocks) is conservative: frames
// with it (the default) are bitwise those without, for every block shape, method and degree,
// with the eye outside the volume or inside it.
TEST_F(Cuda, CullingLeavesFramesBitwiseUnchanged) {
  CudaRenderer gpu;
  for (const test::Scene& scene : culling_scenes())
    for (int d = 1; d <= 3; ++d) {
      const Octree tree = Octree::build(scene.volume.grid(), d, 4);
      const CudaScene on_device = gpu.upload(scene.volume, tree);
      for (Method m : {Method::kExact, Method::kSampling})
        for (const auto& [x, y] : {std::pair{8, 8}, std::pair{32, 4}, std::pair{1, 32}}) {
          gpu.set_block(x, y);
          RenderSettings plain;
          plain.method = m;
          plain.cull_block = 0;
          RenderSettings culled = plain;
          culled.cull_block = RenderSettings{}.cull_block;
          const Frame a = gpu.render(on_device, scene.camera, scene.iso, plain);
          const Frame b = gpu.render(on_device, scene.camera, scene.iso, culled);
          const std::string what = "degree " + std::to_string(d) + (m == Method::kExact ? " exact" : " sampling") +
                                   ", blocks " + std::to_string(x) + "x" + std::to_string(y);
          EXPECT_GT(a.hits, 0) << what;
          EXPECT_EQ(a.depth, b.depth) << what;
          EXPECT_EQ(a.normal, b.normal) << what;
          EXPECT_EQ(a.rgba, b.rgba) << what;
          EXPECT_EQ(a.hits, b.hits) << what;
        }
    }
}

} // namespace
} // namespace waveiso
