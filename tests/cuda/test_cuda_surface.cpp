// The CUDA surface renderer against the CPU surface renderer: the Figure 4 surfaces (and (c)
// from below, the paper's (d)), a degree-12 and a degree-18 surface, by our method (both
// compositions) and the frustum form, with every root finder this build has kernels for, in the
// paper's fixed-iteration setting and the tolerance mode. Input checks and the device status
// run on every machine; the frame comparisons skip (with cuda_status()'s reason) without a GPU.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../../bench/figure4.h"
#include "../../src/cuda/cuda_surface.h"
#include "../../src/cuda/frame_agreement.h"

namespace waveiso {
namespace {

class CudaSurface : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cuda_status().available) GTEST_SKIP() << "CUDA backend not available: " << cuda_status().reason;
  }
};

std::vector<RootFinder> finders() { // those with surface kernels in this build
  if (!cuda_status().all_surface_finders) return {RootFinder::kLR81};
  return {RootFinder::kLR81, RootFinder::kMR07, RootFinder::kRegulaFalsi, RootFinder::kSturm};
}

struct Case {
  std::string name;
  AlgebraicSurface surface;
  Camera camera;
};

// Beyond Figure 4: tensor degrees 4 and 6 (run-time loop bounds on both backends), total degree
// 12 and 18.
std::vector<Case> cases(int size) {
  std::vector<Case> out;
  for (const bench::Example& e : bench::figure4()) out.push_back({e.label, e.surface(), bench::framing(e.half, size)});
  const bench::Example c = bench::figure4()[2];
  out.push_back({"(d)", c.surface(), bench::framing(c.half, size, {-0.47, 0.67, -0.5})});
  for (const bench::Example& e : bench::high_degree()) out.push_back({e.label, e.surface(), bench::framing(e.half, size)});
  return out;
}

// The settings of EveryMethodAndFinderMatchesTheCpu for one finder and tolerance: our method
// with its automatic composition, each composition forced, and the frustum form.
std::vector<SurfaceSettings> method_settings(RootFinder f, float tolerance) {
  std::vector<SurfaceSettings> settings(4);
  settings[1].composition = SurfaceComposition::kHomogeneous;
  settings[2].composition = SurfaceComposition::kTensor;
  settings[3].method = SurfaceMethod::kFrustum;
  for (SurfaceSettings& s : settings) {
    s.root_finder = f;
    s.tolerance = tolerance;
  }
  return settings;
}

// The frames of ImageSizesOffTheTileGridAndRepeatedFrames: surface (c) at sizes no tile divides
// (1x4 to 300x303), then (a), in that order.
std::vector<Case> off_grid_cases() {
  std::vector<Case> out;
  const bench::Example e = bench::figure4()[2];
  for (const int size : {1, 7, 65, 300}) {
    Camera cam = bench::framing(e.half, size);
    cam.height = size + 3;
    out.push_back({e.label, e.surface(), cam});
  }
  const bench::Example a = bench::figure4()[0];
  out.push_back({a.label, a.surface(), bench::framing(a.half, 64)});
  return out;
}

std::string config_name(const Case& c, const SurfaceSettings& s) {
  std::string n = c.name + (s.method == SurfaceMethod::kFrustum ? " frustum" : " exact");
  if (s.composition) n += *s.composition == SurfaceComposition::kTensor ? " tensor" : " homogeneous";
  return n + " finder " + std::to_string(int(s.root_finder)) + (s.tolerance > 0 ? " tolerance" : " fixed");
}

// Tolerances: the backends run the same per-pixel code and differ in rounding only (nvcc's FMA
// contraction, powf). Measured stand-in for that rounding: the CPU renderer built with -mfma
// -ffp-contract=fast against the default build, these six surfaces at 160², every method and
// finder, fixed iterations and tolerance mode (144 frames): LR81 and RF depths within 7.1e-5,
// no hit-or-miss difference; MR07 (which stalls near double roots, roots/mr07.h) depths within
// 6.9e-3, up to 2 hits per frame beyond 1e-3; Sturm depths within 7e-5, but at degrees 12 and
// 18 one interior pixel per frame where one build's Sturm count misses a simple root that LR81
// and RF find at the same depth in both (a property of the finder at high degree, not of a
// backend); normals within 0.27 degrees, colours within 1 level. Limits: depth 1e-3 world units
// (a box of side 3 to 4 seen from about 10 units), MR07 1e-2; outliers of each kind (tangent
// rays) up to 0.1 % of the hits or 4 pixels; hit-or-miss differences off the silhouette none,
// but up to 4 for Sturm above degree 9.
FrameAgreementLimits limits_for(const Case& c, const SurfaceSettings& s) {
  FrameAgreementLimits l;
  l.depth_tol = s.root_finder == RootFinder::kMR07 ? 1e-2 : 1e-3;
  if (s.root_finder == RootFinder::kSturm && c.surface.degree() > 9) l.off_silhouette = 4;
  return l;
}

void expect_agreement(CudaSurfaceRenderer& gpu, CpuSurfaceRenderer& cpu, const Case& c, const SurfaceSettings& s) {
  const SurfaceFrame ref = cpu.render(c.surface, c.camera, s);
  CudaTimings timings;
  const SurfaceFrame got = gpu.render(c.surface, c.camera, s, &timings);
  ASSERT_EQ(got.frame.width, ref.frame.width);
  ASSERT_EQ(got.frame.height, ref.frame.height);
  ASSERT_EQ(got.frame.depth.size(), ref.frame.depth.size());
  const FrameAgreementLimits limits = limits_for(c, s);
  const FrameAgreement a = compare_frames(ref.frame, got.frame, limits);
  EXPECT_EQ(a.problem(limits), "") << config_name(c, s);
  EXPECT_GT(a.hits_ref, a.pixels / 50) << config_name(c, s) << ": the view should show the surface";
  std::int64_t finite = 0;
  for (float d : got.frame.depth) finite += std::isfinite(d);
  EXPECT_EQ(got.frame.hits, finite) << "the kernel's hit count";
  EXPECT_EQ(got.frame.rays, a.pixels);
  EXPECT_EQ(got.composition, ref.composition);
  EXPECT_EQ(got.degree, ref.degree);
  EXPECT_EQ(got.iterations, ref.iterations);
  // rays that meet the box: the same clip in float, so equal but for a few rays along its outline
  EXPECT_LE(std::abs(got.box_rays - ref.box_rays), 4 + ref.box_rays / 1000) << config_name(c, s);
  EXPECT_GT(got.root_iterations, 0);
  EXPECT_GT(timings.kernel_ms, 0.0);
}

// ---- on every machine -----------------------------------------------------------------------

TEST(CudaSurfaceInputs, BadInputIsAnErrorBeforeAnyDeviceWork) {
  const bench::Example e = bench::figure4()[0];
  const AlgebraicSurface surface = e.surface();
  CudaSurfaceRenderer r;
  const auto message = [&](const Camera& cam, const SurfaceSettings& s) {
    try {
      r.render(surface, cam, s);
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    } catch (const BackendUnavailable&) {
      return std::string("(reached the device)");
    }
    return std::string("(rendered)");
  };
  const Camera good = bench::framing(e.half, 16);
  Camera same = good;
  same.target = same.eye;
  EXPECT_EQ(message(same, {}), "eye and target coincide");
  Camera big = good;
  big.width = kMaxImageSide + 1;
  EXPECT_EQ(message(big, {}), "image size 16385x16 exceeds 16384 pixels per side");
  SurfaceSettings tolerance;
  tolerance.tolerance = -1.0f;
  EXPECT_EQ(message(good, tolerance), "tolerance must be finite and >= 0");
}

// The device tests' premise about the CPU's frames, checked where there is no device too: every
// view shows the surface (expect_agreement wants a fiftieth of the pixels hit), so that a first
// GPU run can fail only on the device's frames.
TEST(CudaSurfaceScenes, TheCpuFramesShowTheSurface) {
  CpuSurfaceRenderer cpu(0);
  const auto expect_surface = [&](const Case& c, const SurfaceSettings& s) {
    const SurfaceFrame f = cpu.render(c.surface, c.camera, s);
    EXPECT_GT(f.frame.hits, std::int64_t(c.camera.width) * c.camera.height / 50) << config_name(c, s);
  };
  for (const Case& c : cases(96))
    for (RootFinder f : {RootFinder::kLR81, RootFinder::kMR07, RootFinder::kRegulaFalsi, RootFinder::kSturm})
      for (const float tolerance : {0.0f, 1e-6f})
        for (const SurfaceSettings& s : method_settings(f, tolerance)) expect_surface(c, s);
  for (const Case& c : off_grid_cases()) expect_surface(c, SurfaceSettings{});
}

TEST(CudaSurfaceInputs, WithoutADeviceSaysWhy) {
  const CudaStatus& s = cuda_status();
  if (s.available) GTEST_SKIP() << "a device is present: " << s.device;
  const bench::Example e = bench::figure4()[0];
  CudaSurfaceRenderer r;
  try {
    r.render(e.surface(), bench::framing(e.half, 16), {});
    ADD_FAILURE() << "rendered without a device";
  } catch (const BackendUnavailable& ex) {
    EXPECT_EQ(std::string(ex.what()), "CUDA backend not available: " + s.reason);
  }
}

// ---- on a device ----------------------------------------------------------------------------

TEST_F(CudaSurface, EveryMethodAndFinderMatchesTheCpu) {
  CudaSurfaceRenderer gpu;
  CpuSurfaceRenderer cpu(0);
  for (const Case& c : cases(96))
    for (RootFinder f : finders())
      for (const float tolerance : {0.0f, 1e-6f})
        for (const SurfaceSettings& s : method_settings(f, tolerance)) expect_agreement(gpu, cpu, c, s);
}

TEST_F(CudaSurface, ImageSizesOffTheTileGridAndRepeatedFrames) {
  CudaSurfaceRenderer gpu;
  CpuSurfaceRenderer cpu(0);
  // buffers grow and are reused; the last case, another surface, is re-uploaded, not drawn with
  // the last one's coefficients
  for (const Case& c : off_grid_cases()) expect_agreement(gpu, cpu, c, SurfaceSettings{});
}

TEST_F(CudaSurface, ARootFinderWithoutKernelsIsUnavailable) {
  if (cuda_status().all_surface_finders) GTEST_SKIP() << "every root finder has surface kernels in this build";
  const bench::Example e = bench::figure4()[0];
  SurfaceSettings s;
  s.root_finder = RootFinder::kSturm;
  CudaSurfaceRenderer gpu;
  EXPECT_THROW(gpu.render(e.surface(), bench::framing(e.half, 16), s), BackendUnavailable);
}

} // namespace
} // namespace waveiso
