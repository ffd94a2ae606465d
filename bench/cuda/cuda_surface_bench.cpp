// The paper's Figure 4 on a GPU: time per frame of our method against the frustum form of
// Reimers & Seland [RS08] for the three Figure 4 surfaces (degrees 3, 6, 9), viewports 256² to
// 1024², both with 6(d+1) fixed LR81 iterations as the paper configured them, measured in one
// run; the kernel's time apart from the per-frame setup (screen bounds, the frustum form and the
// upload of its tables) and the frame's download. Every timed configuration's frame is first
// checked against the CPU surface renderer's (frame_agreement.h, the limits of
// tests/cuda/test_cuda_surface.cpp); a disagreement is printed and saved in the JSON
// (disagreements.h), the run goes on, and it exits 1. The JSON is rewritten after each surface.
//
//   cuda_surface_bench [--quick] [--smoke] [--status] [--json PATH]
//
// --smoke renders every method, composition and root finder of this build once on small
// images, checked against the CPU and not timed (the run that scripts/gpu-check puts under
// compute-sanitizer). --status prints the device, or why there is none (exit status 2, as for
// every run without a usable device).
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "../../src/cuda/cuda_surface.h"
#include "../../src/cuda/frame_agreement.h"
#include "../cli.h"
#include "disagreements.h"
#include "gpu_bench_start.h"
#include "../figure4.h"
#include "../report.h"

namespace waveiso::bench {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The limits of tests/cuda/test_cuda_surface.cpp for the Figure 4 degrees (see there for why).
FrameAgreementLimits limits_for(const SurfaceSettings& s) {
  FrameAgreementLimits l;
  l.depth_tol = s.root_finder == RootFinder::kMR07 ? 1e-2 : 1e-3;
  return l;
}

Disagreements disagreements("cuda_surface_bench");

void check_agreement(const Frame& cpu, const Frame& gpu, const SurfaceSettings& s, const std::string& what) {
  disagreements.check(cpu, gpu, limits_for(s), what);
}

struct GpuTimes {
  double kernel_ms, download_ms, setup_ms, frame_ms;
  SurfaceFrame last;
};

GpuTimes time_gpu(CudaSurfaceRenderer& gpu, const AlgebraicSurface& surface, const Camera& cam,
                  const SurfaceSettings& s, int reps) {
  gpu.render(surface, cam, s); // warm-up (module load, caches, the surface's upload)
  std::vector<double> kernel, download, setup, frame;
  GpuTimes t{};
  for (int i = 0; i < reps; ++i) {
    CudaTimings ct;
    t.last = gpu.render(surface, cam, s, &ct);
    kernel.push_back(ct.kernel_ms);
    download.push_back(ct.download_ms);
    setup.push_back(t.last.setup_ms);
    frame.push_back(t.last.frame.render_ms);
  }
  t.kernel_ms = median(kernel);
  t.download_ms = median(download);
  t.setup_ms = median(setup);
  t.frame_ms = median(frame);
  return t;
}

// Every method, composition and root finder of this build once per Figure 4 surface, and both
// compositions with LR81 on the surfaces of degree 12 and 18 (the kernels whose loop bounds are
// run-time values), on small images, against the CPU.
int smoke() {
  CudaSurfaceRenderer gpu;
  CpuSurfaceRenderer cpu(0);
  const int finders = cuda_status().all_surface_finders ? 4 : 1;
  int configurations = 0;
  for (const Example& e : figure4()) {
    const AlgebraicSurface surface = e.surface();
    const Camera cam = framing(e.half, 48);
    for (int m = 0; m < 3; ++m)
      for (int f = 0; f < finders; ++f) {
        SurfaceSettings s;
        if (m < 2) s.composition = m == 0 ? SurfaceComposition::kHomogeneous : SurfaceComposition::kTensor;
        else s.method = SurfaceMethod::kFrustum;
        s.root_finder = RootFinder(f);
        const SurfaceFrame g = gpu.render(surface, cam, s), c = cpu.render(surface, cam, s);
        check_agreement(c.frame, g.frame, s, std::string(e.label) + ", configuration " + std::to_string(3 * f + m));
        ++configurations;
      }
  }
  for (const Example& e : high_degree()) {
    const AlgebraicSurface surface = e.surface();
    const Camera cam = framing(e.half, 48);
    for (SurfaceComposition composition : {SurfaceComposition::kHomogeneous, SurfaceComposition::kTensor}) {
      SurfaceSettings s;
      s.composition = composition;
      const SurfaceFrame g = gpu.render(surface, cam, s), c = cpu.render(surface, cam, s);
      check_agreement(c.frame, g.frame, s, std::string(e.label) + ", composition " + std::to_string(int(composition)));
      ++configurations;
    }
  }
  std::cout << "smoke: " << configurations << " surface configurations rendered on " << cuda_status().device << ", "
            << (disagreements.exit_status() == 0 ? "each agreeing with the CPU" : "NOT all agreeing with the CPU")
            << '\n';
  return disagreements.exit_status();
}

int run(int argc, char** argv) {
  const GpuBenchStart start = start_gpu_bench(argc, argv, "cuda_surface");
  if (start.exit) return *start.exit;
  const BenchOptions& opt = start.options;
  const CudaStatus& status = cuda_status();
  if (start.smoke) return smoke();

  const std::vector<int> sizes = opt.quick ? std::vector<int>{256, 512} : std::vector<int>{256, 512, 768, 1024};
  const int reps = opt.quick ? 3 : 10;
  CudaSurfaceRenderer gpu;
  CpuSurfaceRenderer cpu(0);
  std::cout << "# Figure 4 on the GPU: our method vs the frustum form [RS08], 6(d+1) LR81 iterations\n\ndevice: "
            << status.device << "\nnvcc: " << WAVEISO_BENCH_CUDA_COMPILER << ", architectures "
            << WAVEISO_BENCH_CUDA_ARCHITECTURES << "\nhost: " << cpu_model() << " (CPU reference frames on "
            << cpu.threads() << " threads)\nload average: " << load_average() << "\nblock: "
            << CudaSurfaceRenderer::kBlockX << "x" << CudaSurfaceRenderer::kBlockY << " threads, median of " << reps
            << " frames after a warm-up\n";

  Table frames{"Kernel ms per frame (6(d+1) LR81 iterations, as the paper configured both)",
               {"surface", "d", "viewport", "ours (auto)", "frustum form", "FF / ours", "hits", "box rays"}, {}};
  Table split{"Where a frame's time goes: setup (host precomputation + table upload), kernel, download, whole frame (ms)",
              {"surface", "viewport", "ours setup", "ours kernel", "ours download", "ours frame", "FF setup",
               "FF kernel", "FF download", "FF frame"}, {}};
  Json results = Json::array();
  const auto save = [&](bool complete) {
    write_json(opt.json_path,
               gpu_run_json(CudaSurfaceRenderer::kBlockX, CudaSurfaceRenderer::kBlockY, complete, disagreements)
                   .set("repetitions", reps)
                   .set("results", results));
  };
  for (const Example& e : figure4()) {
    const AlgebraicSurface surface = e.surface();
    for (const int size : sizes) {
      const Camera cam = framing(e.half, size);
      SurfaceSettings ours, ff;
      ours.tolerance = ff.tolerance = 0.0f; // the paper's fixed iterations
      ff.method = SurfaceMethod::kFrustum;
      const GpuTimes to = time_gpu(gpu, surface, cam, ours, reps), tf = time_gpu(gpu, surface, cam, ff, reps);
      const std::string what = std::string(e.label) + " " + std::to_string(size) + "²";
      const SurfaceFrame co = cpu.render(surface, cam, ours), cf = cpu.render(surface, cam, ff);
      check_agreement(co.frame, to.last.frame, ours, what + " ours");
      check_agreement(cf.frame, tf.last.frame, ff, what + " frustum form");
      if (to.last.frame.hits == 0) disagreements.check("no hits: wrong surface or camera", what);
      const int d = surface.degree();
      frames.rows.push_back({std::string(e.label) + " " + e.formula, fmt_int(d), std::to_string(size) + "²",
                             fmt(to.kernel_ms), fmt(tf.kernel_ms), fmt(tf.kernel_ms / to.kernel_ms, 3),
                             fmt_int(to.last.frame.hits), fmt_int(to.last.box_rays)});
      split.rows.push_back({e.label, std::to_string(size) + "²", fmt(to.setup_ms), fmt(to.kernel_ms),
                            fmt(to.download_ms), fmt(to.frame_ms), fmt(tf.setup_ms), fmt(tf.kernel_ms),
                            fmt(tf.download_ms), fmt(tf.frame_ms)});
      const auto times = [](const GpuTimes& t) {
        return Json::object().set("setup_ms", t.setup_ms).set("kernel_ms", t.kernel_ms)
            .set("download_ms", t.download_ms).set("frame_ms", t.frame_ms);
      };
      results.push(Json::object()
                       .set("surface", e.label).set("formula", e.formula).set("degree", d).set("viewport", size)
                       .set("iterations", to.last.iterations).set("hits", double(to.last.frame.hits))
                       .set("box_rays", double(to.last.box_rays))
                       .set("composition", to.last.composition == SurfaceComposition::kTensor ? "tensor" : "homogeneous")
                       .set("ours", times(to)).set("frustum", times(tf))
                       .set("frustum_over_ours_kernel", tf.kernel_ms / to.kernel_ms)
                       .set("cpu_ms", Json::object().set("ours", co.frame.render_ms).set("frustum", cf.frame.render_ms)));
    }
    save(false);
  }
  frames.print();
  split.print();
  save(true);
  return disagreements.exit_status();
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::guarded_main("cuda_surface_bench", waveiso::bench::run, argc, argv); }
