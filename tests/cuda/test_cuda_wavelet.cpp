// The wavelet reconstruction kernels (src/cuda/cuda_lod.h) against the CPU's reconstruction, on
// a device: the same chunks valid and active, the same octree stop flags, and coefficients equal
// to rounding, over a sequence of frames (full resolution, mixed levels, an incremental move, a
// frame on the CPU in between) and every degree. Without a device the suite checks that asking
// for the kernels is a clear error. tests/cpp/test_gather_job.cpp runs the kernels' bodies on the
// host, bit for bit against the CPU, on every machine.
#include <gtest/gtest.h>

#include <vector>

#include "../../src/cuda/cuda_lod.h"
#include "../../src/cuda/frame_agreement.h"
#include "../wavelet_scene.h"
#include "test_scenes.h"

namespace waveiso {
namespace {

Volume bumpy_ball(int n) { return test::rippled_ball(n, {30.3, 28.9, 31.6}); }

// The mixed-level frame of MultiresolutionFramesEqualTheCpuFrames: about half the hits at level 1.
struct MixedFrame {
  static constexpr float kIso = 25.0f, kEpsilon = 0.1125f;
  Volume volume = bumpy_ball(64);
  WaveletHierarchy hierarchy;
  Camera camera{{-20, 10, 55}, {30, 29, 31}, {0, 0, 1}, 55.0, 160, 120};
  explicit MixedFrame(int degree) : hierarchy(WaveletHierarchy::build(volume, degree, 2, 8)) {}
};

// Every root finder with SB2, then the sampling method.
std::vector<RenderSettings> mixed_frame_settings() { return test::configurations({Composition::kSB2}); }

// The device test's premises about the CPU's frames, checked where there is no device too: a
// tenth of the pixels hit, and some at a coarse level.
TEST(CudaWavelet, TheCpuFramesOfTheMixedLevelTestMixLevels) {
  for (int degree = 1; degree <= 3; ++degree) {
    const MixedFrame m(degree);
    ThreadPool pool(2);
    LodReconstruction lod(m.hierarchy, m.volume, 4);
    lod.update(m.camera.eye, MixedFrame::kIso, MixedFrame::kEpsilon, pool);
    CpuRenderer cpu(2);
    bool mixed = false;
    for (const RenderSettings& s : mixed_frame_settings()) {
      const Frame f = cpu.render(lod, m.camera, MixedFrame::kIso, s);
      EXPECT_GT(f.hits, std::int64_t(f.width) * f.height / 10) << "degree " << degree;
      for (std::uint8_t level : f.level) mixed = mixed || (level != 0 && level != kNoLevel);
    }
    EXPECT_TRUE(mixed) << "degree " << degree << ": the frame should show a coarse level";
  }
}

TEST(CudaWavelet, UnavailableIsAClearError) {
  if (cuda_status().available) GTEST_SKIP() << "a device is present";
  const Volume v = bumpy_ball(20);
  const WaveletHierarchy h = WaveletHierarchy::build(v, 3, 1, 8);
  try {
    CudaChunkReconstructor r(h);
    ADD_FAILURE() << "constructed without a device";
  } catch (const BackendUnavailable& e) {
    EXPECT_EQ(std::string(e.what()), "CUDA backend not available: " + cuda_status().reason);
  }
}

// Tolerance: the kernels sum the same products in the same order as the CPU, but nvcc contracts
// a·b + c into fused multiply-adds; three stages of at most 5 taps × 2 terms bound the drift
// to about 30 roundings of the largest coefficient: 30 · 2^-24 < 2e-6 relative, taken as 1e-5.
class CudaWaveletDegree : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    if (!cuda_status().available) GTEST_SKIP() << "CUDA backend not available: " << cuda_status().reason;
  }
};

TEST_P(CudaWaveletDegree, KernelsEqualTheCpuReconstruction) {
  const int D = GetParam();
  const Volume v = bumpy_ball(64);
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  ThreadPool pool(2);
  LodReconstruction cpu(h, v, 4), gpu(h, v, 4);
  CudaChunkReconstructor device(h);
  const test::LodFrame steps[] = {{{-50, 10, 40}, 0.0f, true, "full resolution"},
                                  {{-50, 10, 40}, 0.03125f, true, "mixed levels"},
                                  {{-45, 18, 42}, 0.03125f, true, "after a small move (incremental)"},
                                  {{-25, 80, 40}, 0.05f, false, "a frame on the CPU"},
                                  {{-27, 78, 38}, 0.05f, true, "back on the device"}};
  for (const test::LodFrame& s : steps) {
    SCOPED_TRACE(s.name);
    const LodStats a = cpu.update(s.eye, 25.0f, s.epsilon, pool);
    const LodStats b = gpu.update(s.eye, 25.0f, s.epsilon, pool, s.on_device ? &device : nullptr);
    EXPECT_EQ(a.chunks_active, b.chunks_active);
    EXPECT_EQ(a.chunks_valid, b.chunks_valid);
    if (s.on_device && b.chunks_reconstructed > 0) {
      EXPECT_GT(device.timings().kernel_ms, 0.0);
      EXPECT_GT(device.timings().launches, 0);
    }
    ASSERT_NO_FATAL_FAILURE(test::expect_same_reconstruction(cpu, gpu, 1e-5f));
  }
  EXPECT_GT(device.device_bytes(), h.memory_bytes() / 2);
}

// A mixed-level frame on the device against the CPU's frame of the same reconstruction: SB2 with
// every root finder and the sampling method (the tolerances of test_cuda_render.cpp), the level
// of each pixel included.
TEST_P(CudaWaveletDegree, MultiresolutionFramesEqualTheCpuFrames) {
  const MixedFrame m(GetParam());
  const WaveletHierarchy& h = m.hierarchy;
  const Camera& cam = m.camera;
  ThreadPool pool(2);
  LodReconstruction lod(h, m.volume, 4);
  CudaChunkReconstructor device(h);
  CpuRenderer cpu(2);
  CudaRenderer gpu;
  lod.update(cam.eye, MixedFrame::kIso, MixedFrame::kEpsilon, pool, &device);
  bool mixed = false;
  for (const RenderSettings& s : mixed_frame_settings()) {
    const Frame ref = cpu.render(lod, cam, MixedFrame::kIso, s);
    const Frame got = gpu.render(lod, device, cam, MixedFrame::kIso, s);
    FrameAgreementLimits limits;
    limits.depth_tol = (s.method == Method::kExact && s.root_finder == RootFinder::kMR07) ? 1e-2 : 1e-3;
    const FrameAgreement a = compare_frames(ref, got, limits);
    EXPECT_EQ(a.problem(limits), "") << "finder " << int(s.root_finder) << ", method " << int(s.method);
    EXPECT_GT(a.hits_ref, a.pixels / 10);
    std::int64_t level_differs = 0;
    for (std::size_t p = 0; p < ref.level.size(); ++p) {
      level_differs += (ref.level[p] != got.level[p]);
      mixed = mixed || (ref.level[p] != 0 && ref.level[p] != kNoLevel);
    }
    EXPECT_LE(level_differs, a.mask_differs + a.depth_outliers) << "only where the hits differ";
    RenderSettings unculled = s; // screen-block culling (the default) is conservative: bitwise
    unculled.cull_block = 0;
    const Frame plain = gpu.render(lod, device, cam, MixedFrame::kIso, unculled);
    EXPECT_EQ(plain.depth, got.depth) << "culled vs unculled, finder " << int(s.root_finder);
    EXPECT_EQ(plain.normal, got.normal) << "culled vs unculled, finder " << int(s.root_finder);
    EXPECT_EQ(plain.rgba, got.rgba) << "culled vs unculled, finder " << int(s.root_finder);
    EXPECT_EQ(plain.level, got.level) << "culled vs unculled, finder " << int(s.root_finder);
  }
  EXPECT_TRUE(mixed) << "the frame should show a coarse level";
  RenderSettings other;
  other.composition = Composition::kSB0;
  EXPECT_THROW(gpu.render(lod, device, cam, MixedFrame::kIso, other), BackendUnavailable);
  lod.update(cam.eye, MixedFrame::kIso, 0.1f, pool); // on the CPU: the device's levels are stale now
  EXPECT_THROW(gpu.render(lod, device, cam, MixedFrame::kIso, RenderSettings{}), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Degrees, CudaWaveletDegree, ::testing::Values(1, 2, 3));

} // namespace
} // namespace waveiso
