// Table 3 of the paper on a GPU: the CUDA renderer at 1024×768 on the datasets of render_bench,
// tri-linear, tri-quadratic, tri-cubic and the sampling baseline, with the kernel's time apart
// from the transfers (scene upload once, frame download every frame); then the thread-block
// shape, every composition × root finder, and the octree leaf size. Every timed configuration's
// frame is checked against the CPU renderer's (frame_agreement.h); a disagreement is printed
// where it happened and saved in the JSON (disagreements.h), the run goes on, and it exits 1.
// The JSON is rewritten after each dataset ("complete": false until the end), so a run stopped
// part-way keeps what it measured.
//
//   cuda_render_bench [--quick] [--smoke] [--status] [--data DIR] [--json PATH]
//
// --smoke renders every configuration once on small images, checked against the CPU and not
// timed: the run that scripts/gpu-check puts under compute-sanitizer. --status prints the
// device, or why there is none (exit status 2, as for every run without a usable device).
// Without the shared data, generated Marschner–Lobb volumes stand in (and the output says so). Gzip-compressed volumes
// are read through `gzip -dc` (no zlib needed on a GPU machine).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "../../src/cuda/cuda_backend.h"
#include "../../src/cuda/frame_agreement.h"
#include "../cli.h"
#include "disagreements.h"
#include "gpu_bench_start.h"
#include "../report.h"
#include "../table3.h"
#include "../volume.h"
#include "dataset_files.h"

namespace waveiso::bench {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// A volume to render: a Table 3 dataset (paper_column >= 0), or a generated stand-in.
struct BenchVolume {
  std::string label, stands_for;
  int paper_column; // column of kPaperFps, -1 for none
  float iso;
  waveiso::Volume volume;
};

// The datasets of `dir` (the first `limit` columns, those no larger than max_side), or, if none
// is there, generated Marschner–Lobb volumes (iso 127.5) of the given sides, said so.
std::vector<BenchVolume> bench_volumes(const std::string& dir, int limit, int max_side,
                                       std::initializer_list<int> generated_sides) {
  std::vector<BenchVolume> out;
  int col = 0;
  for (const Dataset& ds : kDatasets) {
    const int c = col++;
    if (c >= limit || ds.n[0] > max_side) continue;
    if (std::optional<waveiso::Volume> v = load(ds, dir)) {
      out.push_back({ds.label, ds.paper_column, c, ds.iso, std::move(*v)});
    } else {
      std::cout << ds.label << ": " << dir << "/" << ds.file << " missing or truncated, skipped\n";
    }
  }
  if (!out.empty()) return out;
  std::cout << "no dataset found in " << dir << ": rendering generated Marschner-Lobb volumes instead\n";
  for (int n : generated_sides) {
    const bench::Volume ml = marschner_lobb_volume(n);
    out.push_back({"Marschner-Lobb " + std::to_string(n) + "³ (generated)", "-", -1, ml.iso,
                   waveiso::Volume::from_samples(ml.data.data(), n, n, n, {1, 1, 1}, {0, 0, 0})});
  }
  return out;
}

// The agreement limits of tests/cuda (see there for why).
FrameAgreementLimits limits_for(const RenderSettings& s, double voxel) {
  FrameAgreementLimits l;
  l.depth_tol = ((s.method == Method::kExact && s.root_finder == RootFinder::kMR07) ? 1e-2 : 1e-3) * voxel;
  return l;
}

Disagreements disagreements("cuda_render_bench");

// The CPU frame of `cpu` (rendered here) against the GPU frame, recorded where they differ.
void check_agreement(CpuRenderer& cpu, const waveiso::Volume& v, const Octree& tree, const Camera& cam, float iso,
                     const RenderSettings& s, const Frame& gpu, const std::string& what) {
  disagreements.check(cpu.render(v, tree, cam, iso, s), gpu, limits_for(s, 1.0), what);
}

struct GpuTimes {
  double kernel_ms, download_ms, frame_ms;
  Frame last;
};

GpuTimes time_gpu(CudaRenderer& gpu, const CudaScene& scene, const Camera& cam, float iso,
                  const RenderSettings& s, int reps) {
  gpu.render(scene, cam, iso, s); // warm-up (module load, caches)
  std::vector<double> kernel, download, frame;
  GpuTimes t{};
  for (int i = 0; i < reps; ++i) {
    CudaTimings ct;
    t.last = gpu.render(scene, cam, iso, s, &ct);
    kernel.push_back(ct.kernel_ms);
    download.push_back(ct.download_ms);
    frame.push_back(t.last.render_ms);
  }
  t.kernel_ms = median(kernel);
  t.download_ms = median(download);
  t.frame_ms = median(frame);
  return t;
}

const char* const kMethodNames[] = {"tri-linear", "tri-quadratic", "tri-cubic", "sampling"};

RenderSettings settings_of(int m) {
  RenderSettings s;
  if (m == 3) s.method = Method::kSampling;
  return s;
}

// Every configuration once, on a small image of a small volume, against the CPU.
int smoke(const BenchOptions& opt) {
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  int configurations = 0;
  // Bucky (or a generated stand-in): the smallest volume suffices, and keeps memcheck quick.
  for (const BenchVolume& bv : bench_volumes(opt.data_dir, 1, 128, {41})) {
    const waveiso::Volume& v = bv.volume;
    const Camera cam = framing_camera(v, 64, 48);
    for (int d = 1; d <= 3; ++d) {
      const Octree tree = Octree::build(v.grid(), d, Octree::kDefaultLeafCells);
      const CudaScene scene = gpu.upload(v, tree);
      for (int m = 0; m <= 20; ++m) { // 5 compositions × 4 finders, then sampling
        RenderSettings s;
        s.composition = Composition(m / 4 % 5);
        s.root_finder = RootFinder(m % 4);
        if (m == 20) s.method = Method::kSampling;
        check_agreement(cpu, v, tree, cam, bv.iso, s, gpu.render(scene, cam, bv.iso, s),
                        bv.label + ", degree " + std::to_string(d) + ", configuration " + std::to_string(m));
        ++configurations;
      }
    }
  }
  std::cout << "smoke: " << configurations << " configurations rendered on " << cuda_status().device << ", "
            << (disagreements.exit_status() == 0 ? "each agreeing with the CPU" : "NOT all agreeing with the CPU")
            << '\n';
  return disagreements.exit_status();
}

int run(int argc, char** argv) {
  const GpuBenchStart start = start_gpu_bench(argc, argv, "cuda_render");
  if (start.exit) return *start.exit;
  const BenchOptions& opt = start.options;
  const CudaStatus& status = cuda_status();
  if (start.smoke) return smoke(opt);

  const int W = 1024, H = 768, reps = opt.quick ? 3 : 10;
  CudaRenderer gpu;
  CpuRenderer cpu(0);
  std::cout << "# Table 3 on the GPU: CUDA renderer, " << W << "x" << H << "\n\ndevice: " << status.device
            << "\nnvcc: " << WAVEISO_BENCH_CUDA_COMPILER << ", architectures " << WAVEISO_BENCH_CUDA_ARCHITECTURES
            << "\nhost: " << cpu_model() << " (CPU reference frames on " << cpu.threads() << " threads)"
            << "\nload average: " << load_average() << "\nblock: " << gpu.block_x() << "x" << gpu.block_y()
            << " threads, median of " << reps << " frames after a warm-up\n";

  Table fps{"Frames per second: kernel only (paper: GTX 285, and our ratio to it), and with the frame's download to host memory",
            {"dataset", "stands for", "tri-linear", "tri-quadratic", "tri-cubic", "sampling (tri-cubic, 0.5 voxel)"}, {}};
  Table transfer{"Where a tri-cubic frame's time goes: kernel vs transfers",
                 {"dataset", "scene MiB", "pack ms", "upload ms (GB/s)", "kernel ms", "download ms (GB/s)", "frame ms", "Mrays/s (kernel)"}, {}};
  Table leaves{"Octree leaf size b: tri-cubic kernel ms", {"dataset", "b = 2", "b = 4", "b = 8", "b = 16"}, {}};
  Json results = Json::array(), jblocks = Json::array(), jmethods = Json::array();
  const auto save = [&](bool complete) {
    write_json(opt.json_path, gpu_run_json(CudaRenderer::kDefaultBlockX, CudaRenderer::kDefaultBlockY, complete,
                                           disagreements)
                                  .set("datasets", results)
                                  .set("block_shapes", jblocks)
                                  .set("methods", jmethods));
  };
  std::vector<BenchVolume> volumes = bench_volumes(opt.data_dir, opt.quick ? 2 : 4, 1 << 30, {128, 256});
  for (const BenchVolume& bv : volumes) {
    const waveiso::Volume* v = &bv.volume;
    const int col = bv.paper_column;
    const Camera cam = framing_camera(*v, W, H);
    std::vector<std::string> row{bv.label, bv.stands_for};
    Json jd = Json::object().set("dataset", bv.label).set("iso", bv.iso).set("width", W).set("height", H);
    for (int m = 0; m < 4; ++m) {
      const int degree = m < 3 ? m + 1 : 3;
      const RenderSettings s = settings_of(m);
      const Octree tree = Octree::build(v->grid(), degree, Octree::kDefaultLeafCells);
      const CudaScene scene = gpu.upload(*v, tree);
      const GpuTimes t = time_gpu(gpu, scene, cam, bv.iso, s, reps);
      const Frame ref = cpu.render(*v, tree, cam, bv.iso, s);
      disagreements.check(ref, t.last, limits_for(s, 1.0), bv.label + ", " + kMethodNames[m]);
      if (t.last.hits == 0) disagreements.check("no hits: wrong data or camera", bv.label + ", " + kMethodNames[m]);
      const double kernel_fps = 1000.0 / t.kernel_ms, paper = col >= 0 ? kPaperFps[m][col] : NAN;
      row.push_back(fmt(kernel_fps, 4) + (col >= 0 ? " (" + fmt(paper, 3) + ", " + fmt(kernel_fps / paper, 3) + "x)" : "") +
                    ", " + fmt(1000.0 / t.frame_ms, 3) + " to host");
      const double mrays = double(t.last.rays) / (t.kernel_ms * 1e3);
      jd.set(kMethodNames[m], Json::object().set("kernel_ms", t.kernel_ms).set("download_ms", t.download_ms)
                                  .set("frame_ms", t.frame_ms).set("kernel_fps", kernel_fps)
                                  .set("frame_fps", 1000.0 / t.frame_ms).set("mrays_per_s_kernel", mrays)
                                  .set("hits", double(t.last.hits)).set("paper_fps", paper)
                                  .set("ratio_to_paper", kernel_fps / paper)
                                  .set("cpu_ms", ref.render_ms).set("scene_bytes", double(scene.bytes()))
                                  .set("pack_ms", scene.pack_ms()).set("upload_ms", scene.upload_ms()));
      if (m == 2) {
        const double mib = double(scene.bytes()) / double(1 << 20), frame_bytes = double(W) * H * 21.0; // depth, normal, RGBA, level
        transfer.rows.push_back({bv.label, fmt(mib, 3), fmt(scene.pack_ms(), 3),
                                 fmt(scene.upload_ms(), 3) + " (" + fmt(double(scene.bytes()) / (scene.upload_ms() * 1e6), 3) + ")",
                                 fmt(t.kernel_ms, 3), fmt(t.download_ms, 3) + " (" + fmt(frame_bytes / (t.download_ms * 1e6), 3) + ")",
                                 fmt(t.frame_ms, 3), fmt(mrays, 4)});
      }
    }
    if (!opt.quick) {
      std::vector<std::string> leaf_row{bv.label};
      Json jleaf = Json::array();
      for (int b : {2, 4, 8, 16}) {
        const Octree tree = Octree::build(v->grid(), 3, b);
        const CudaScene scene = gpu.upload(*v, tree);
        const GpuTimes t = time_gpu(gpu, scene, cam, bv.iso, {}, reps);
        check_agreement(cpu, *v, tree, cam, bv.iso, {}, t.last, bv.label + ", leaves of " + std::to_string(b));
        leaf_row.push_back(fmt(t.kernel_ms, 3));
        jleaf.push(Json::object().set("b", b).set("kernel_ms", t.kernel_ms));
      }
      leaves.rows.push_back(leaf_row);
      jd.set("leaf_sizes", jleaf);
    }
    results.push(jd);
    fps.rows.push_back(row);
    save(false);
  }
  fps.print();
  transfer.print();
  if (!opt.quick) leaves.print();

  // Thread-block shape and every composition × root finder, on the last (largest) volume.
  const BenchVolume& last = volumes.back();
  const Camera cam = framing_camera(last.volume, W, H);
  const Octree tree = Octree::build(last.volume.grid(), 3, Octree::kDefaultLeafCells);
  const CudaScene scene = gpu.upload(last.volume, tree);
  Table blocks{"Thread-block shape (pixels per block): tri-cubic kernel ms, " + last.label +
                   " (culled per block, the default, and without culling)",
               {"block", "kernel ms", "without culling"}, {}};
  const int shapes[][2] = {{8, 4}, {8, 8}, {16, 8}, {8, 16}, {16, 16}, {32, 2}, {32, 4}, {32, 8}};
  RenderSettings unculled;
  unculled.cull_block = 0;
  for (const auto& [x, y] : shapes) {
    gpu.set_block(x, y);
    const GpuTimes t = time_gpu(gpu, scene, cam, last.iso, {}, reps);
    const GpuTimes u = time_gpu(gpu, scene, cam, last.iso, unculled, reps);
    const std::string shape = std::to_string(x) + "x" + std::to_string(y);
    check_agreement(cpu, last.volume, tree, cam, last.iso, {}, t.last, last.label + ", block " + shape);
    check_agreement(cpu, last.volume, tree, cam, last.iso, unculled, u.last, last.label + ", block " + shape + " unculled");
    blocks.rows.push_back({std::to_string(x) + "x" + std::to_string(y), fmt(t.kernel_ms, 3), fmt(u.kernel_ms, 3)});
    jblocks.push(Json::object().set("x", x).set("y", y).set("kernel_ms", t.kernel_ms)
                     .set("kernel_ms_unculled", u.kernel_ms));
  }
  gpu.set_block(CudaRenderer::kDefaultBlockX, CudaRenderer::kDefaultBlockY);
  blocks.print();
  save(false);

  const char* comp_names[] = {"naive", "PF", "SB0", "SB1", "SB2"};
  Table methods{"Composition × root finder: tri-cubic kernel ms, " + last.label,
                {"composition", "LR81", "MR07", "RF", "Sturm"}, {}};
  for (int c = 0; c < 5; ++c) {
    std::vector<std::string> r{comp_names[c]};
    for (int f = 0; f < 4; ++f) {
      RenderSettings s;
      s.composition = Composition(c);
      s.root_finder = RootFinder(f);
      const GpuTimes t = time_gpu(gpu, scene, cam, last.iso, s, opt.quick ? 1 : 3);
      check_agreement(cpu, last.volume, tree, cam, last.iso, s, t.last,
                      last.label + ", " + comp_names[c] + " × finder " + std::to_string(f));
      r.push_back(fmt(t.kernel_ms, 3));
      jmethods.push(Json::object().set("composition", comp_names[c]).set("finder", f).set("kernel_ms", t.kernel_ms));
    }
    methods.rows.push_back(r);
  }
  methods.print();
  save(true);
  return disagreements.exit_status();
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::guarded_main("cuda_render_bench", waveiso::bench::run, argc, argv); }
