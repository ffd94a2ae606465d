// Table 4 on a GPU: the wavelet gather kernels (src/cuda/cuda_lod.h) against the CPU's
// reconstruction, and the mixed-level frame's render kernel against the plain one, for hydrogen
// 128³ and foot 256³ (tri-cubic, default levels, k = 8, 1024×768, SB2 + LR81) and a sweep of ε:
// a frame's reconstruction from scratch and after a 2° orbit, split into the gather kernels, the
// transfers (flags and work lists up, redone chunks down) and the host's part (activation, plan,
// the octree's min/max), then the render kernel's time. Before timing, every ε's coefficients are
// compared with the CPU's (max |Δ| over the largest coefficient, at most 1e-5), and its GPU frame
// with the CPU frame (frame_agreement.h): a disagreement is printed and saved in the JSON
// (disagreements.h), the run goes on, and it exits 1; so does a run that finds neither volume.
// The JSON is rewritten after each volume.
// The eye is bench/table3.h's framing camera (lod_bench aims at the surface instead, so the
// activation percentages differ from Table 4's).
//
//   cuda_lod_bench [--quick] [--data DIR] [--json PATH]     exit 2 without a usable device
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "../../src/cuda/cuda_lod.h"
#include "../../src/cuda/frame_agreement.h"
#include "../cli.h"
#include "../report.h"
#include "dataset_files.h"
#include "disagreements.h"
#include "gpu_bench_start.h"

namespace waveiso::bench {
namespace {

Vec3<double> orbit_eye(const Camera& c, double degrees) {
  const double r = degrees * 3.14159265358979 / 180.0;
  const Vec3<double> o = c.eye - c.target;
  return c.target + Vec3<double>{o.x * std::cos(r) - o.y * std::sin(r), o.x * std::sin(r) + o.y * std::cos(r), o.z};
}

double max_difference(const LodReconstruction& a, const LodReconstruction& b) {
  double worst = 0;
  for (int l = 0; l <= a.hierarchy().levels(); ++l) {
    const std::vector<float>& x = a.coefficients(l);
    const std::vector<float>& y = b.coefficients(l);
    float scale = 0, diff = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      scale = std::max(scale, std::fabs(x[i]));
      diff = std::max(diff, std::fabs(x[i] - y[i]));
    }
    worst = std::max(worst, scale > 0 ? double(diff) / scale : double(diff));
  }
  return worst;
}

int run(int argc, char** argv) {
  const BenchOptions opt = parse_options(argc, argv, "cuda_lod");
  const CudaStatus& status = cuda_status();
  if (!status.available) {
    std::cerr << "cuda_lod_bench: CUDA backend not available: " << status.reason << '\n';
    return 2;
  }
  const int reps = opt.quick ? 1 : 3;
  const std::vector<float> eps = opt.quick ? std::vector<float>{0.0f, 0.0125f}
                                           : std::vector<float>{0.0f, 0.00375f, 0.0075f, 0.0125f, 0.025f, 0.05f};
  ThreadPool pool(0);
  CpuRenderer cpu_renderer(0);
  CudaRenderer gpu_renderer;
  std::cout << "# Table 4's reconstruction on the GPU (tri-cubic, k = 8)\n\ndevice: " << status.device
            << "\nhost: " << cpu_model() << ", " << pool.size() << " threads\nload average: " << load_average()
            << "\nbest of " << reps << "\n";
  Json results = Json::array();
  Disagreements disagreements("cuda_lod_bench");
  int measured = 0; // volumes
  const auto save = [&](bool complete) {
    write_json(opt.json_path,
               gpu_run_json(CudaRenderer::kDefaultBlockX, CudaRenderer::kDefaultBlockY, complete, disagreements)
                   .set("threads", pool.size())
                   .set("datasets", results));
  };
  const Dataset* sets[] = {&kDatasets[1], &kDatasets[2]};
  for (const Dataset* ds : sets) {
    std::optional<waveiso::Volume> loaded = load(*ds, opt.data_dir);
    if (!loaded) {
      std::cout << ds->label << ": " << opt.data_dir << "/" << ds->file << " missing or truncated, skipped\n";
      continue;
    }
    const waveiso::Volume& v = *loaded;
    const int n[3] = {v.size(0), v.size(1), v.size(2)};
    const int levels = WaveletHierarchy::default_levels(n, WaveletHierarchy::kDefaultChunk);
    const WaveletHierarchy h = WaveletHierarchy::build(v, 3, levels);
    const Camera cam = framing_camera(v, 1024, 768);
    std::size_t device_bytes = 0; // of the largest frame
    double plain_kernel = 1e300;
    {
      const Octree tree = Octree::build(v.grid(), 3, Octree::kDefaultLeafCells);
      const CudaScene scene = gpu_renderer.upload(v, tree);
      for (int r = 0; r <= reps; ++r) { // the first is a warm-up
        CudaTimings t;
        gpu_renderer.render(scene, cam, ds->iso, RenderSettings{}, &t);
        if (r > 0) plain_kernel = std::min(plain_kernel, t.kernel_ms);
      }
    }
    Table t{ds->label + ", iso " + fmt(ds->iso) + ", " + std::to_string(levels) + " levels; plain render kernel " +
                fmt(plain_kernel) + " ms",
            {"ε", "chunks active %", "CPU scratch ms", "GPU scratch ms", "of which kernels", "transfers",
             "host", "CPU orbit ms", "GPU orbit ms", "of which kernels", "chunks redone (orbit)", "max |Δ| / max |c|",
             "render kernel ms", "render / plain"},
            {}};
    Json rows = Json::array();
    for (const float e : eps) {
      double cpu_scratch = 1e300, gpu_scratch = 1e300, cpu_orbit = 1e300, gpu_orbit = 1e300;
      CudaLodTimings scratch_t, orbit_t;
      LodStats st, moved;
      double diff = 0;
      for (int r = 0; r < reps; ++r) {
        LodReconstruction cpu(h, v, LodReconstruction::kDefaultLeafCells), gpu(h, v, LodReconstruction::kDefaultLeafCells);
        cpu_scratch = std::min(cpu_scratch, cpu.update(cam.eye, ds->iso, e, pool).reconstruct_ms);
        CudaChunkReconstructor fresh(h);
        st = gpu.update(cam.eye, ds->iso, e, pool, &fresh);
        if (st.reconstruct_ms < gpu_scratch) {
          gpu_scratch = st.reconstruct_ms;
          scratch_t = fresh.timings();
        }
        diff = std::max(diff, max_difference(cpu, gpu));
        // incremental: 2° from the last frame
        cpu_orbit = std::min(cpu_orbit, cpu.update(orbit_eye(cam, 2.0), ds->iso, e, pool).reconstruct_ms);
        moved = gpu.update(orbit_eye(cam, 2.0), ds->iso, e, pool, &fresh);
        if (moved.reconstruct_ms < gpu_orbit) {
          gpu_orbit = moved.reconstruct_ms;
          orbit_t = fresh.timings();
        }
        diff = std::max(diff, max_difference(cpu, gpu));
      }
      if (diff > 1e-5)
        disagreements.check("coefficients differ by " + fmt(diff, 3) + " of the largest (limit 1e-5)",
                            ds->label + ", ε " + fmt(e));
      // The frame of the last reconstruction (the orbit's eye), on both backends.
      Camera moved_cam = cam;
      moved_cam.eye = orbit_eye(cam, 2.0);
      LodReconstruction lod(h, v, LodReconstruction::kDefaultLeafCells);
      CudaChunkReconstructor on_device(h);
      lod.update(moved_cam.eye, ds->iso, e, pool, &on_device);
      device_bytes = std::max(device_bytes, on_device.device_bytes());
      const Frame ref = cpu_renderer.render(lod, moved_cam, ds->iso, RenderSettings{});
      double render_kernel = 1e300;
      for (int r = 0; r <= reps; ++r) {
        CudaTimings tm;
        const Frame got = gpu_renderer.render(lod, on_device, moved_cam, ds->iso, RenderSettings{}, &tm);
        if (r == 0) {
          disagreements.check(ref, got, FrameAgreementLimits{}, ds->label + ", ε " + fmt(e) + " frame");
        } else {
          render_kernel = std::min(render_kernel, tm.kernel_ms);
        }
      }
      const double active = st.chunks_total ? 100.0 * double(st.chunks_active) / double(st.chunks_total) : 100.0;
      t.rows.push_back({fmt(e), fmt(active), fmt(cpu_scratch), fmt(gpu_scratch), fmt(scratch_t.kernel_ms),
                        fmt(scratch_t.transfer_ms), fmt(gpu_scratch - scratch_t.kernel_ms - scratch_t.transfer_ms),
                        fmt(cpu_orbit), fmt(gpu_orbit), fmt(orbit_t.kernel_ms),
                        fmt_int(moved.chunks_reconstructed) + " / " + fmt_int(moved.chunks_valid), fmt(diff, 2),
                        fmt(render_kernel), fmt(render_kernel / plain_kernel)});
      rows.push(Json::object().set("epsilon", e).set("chunks_active_percent", active)
                    .set("cpu_scratch_ms", cpu_scratch).set("gpu_scratch_ms", gpu_scratch)
                    .set("gpu_scratch_kernel_ms", scratch_t.kernel_ms).set("gpu_scratch_transfer_ms", scratch_t.transfer_ms)
                    .set("cpu_orbit_ms", cpu_orbit).set("gpu_orbit_ms", gpu_orbit)
                    .set("gpu_orbit_kernel_ms", orbit_t.kernel_ms).set("gpu_orbit_transfer_ms", orbit_t.transfer_ms)
                    .set("chunks_redone_orbit", moved.chunks_reconstructed).set("chunks_valid", moved.chunks_valid)
                    .set("max_relative_difference", diff).set("render_kernel_ms", render_kernel)
                    .set("plain_render_kernel_ms", plain_kernel));
    }
    t.print();
    results.push(Json::object().set("dataset", ds->label).set("levels", levels).set("plain_render_kernel_ms", plain_kernel)
                     .set("device_bytes", double(device_bytes)).set("rows", rows));
    ++measured;
    save(false);
  }
  save(true);
  if (measured == 0) {
    std::cerr << "cuda_lod_bench: neither volume found in " << opt.data_dir << ": nothing measured\n";
    return 1;
  }
  return disagreements.exit_status();
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::guarded_main("cuda_lod_bench", waveiso::bench::run, argc, argv); }
