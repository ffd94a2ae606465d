// The paper's Figure 4 on this CPU: time per frame of our method against the frustum form of
// Reimers & Seland [RS08] for single algebraic surfaces, for viewport sizes 256² to 1024² and
// the three Figure 4 polynomials (degrees 3, 6, 9), measured in one run. Both methods use the
// same root finder, configured as the paper configured both: 6(d+1) fixed iterations of LR81.
//
//   surface_bench [--quick] [--json PATH] [--threads N]    (default 1 thread: steadier timings)
//
// Every frame is the whole frame: the frustum form's per-frame precomputation (its "setup") is
// inside its time, and so are the screen bounds that both methods cull with. Before any time is
// reported the two methods' images are compared (hit masks and depths, as tests/cpp check);
// a disagreement is an error (exit 1).
//
// Columns beside the two methods: our method with each composition ("homogeneous", degree d;
// "tensor", the paper's eq. (3) on the box as one cell, degree 3D; "auto", the default, picks
// tensor for (a) and (b), homogeneous for (c); for these surfaces 3D = d, so both give the same
// polynomial), and the frustum form's setup. A second table repeats the
// comparison at one viewport with the finders' tolerance mode (1e-6 of the segment) instead of
// the fixed iterations. A third splits the frame into its per-ray steps (see measure_steps).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <iostream>
#include <string>
#include <vector>

#include "../src/cpu/flush_denormals.h"
#include "../src/cpu/frustum_form.h"
#include "../src/cpu/screen_bounds.h"
#include "../src/cpu/surface_render.h"
#include "cli.h"
#include "figure4.h"
#include "timing.h"
#include "waveiso/algebraic/trace_surface.h"
#include "report.h"

namespace waveiso::bench {
namespace {

// ---- validation -------------------------------------------------------------------------------

struct Agreement {
  long long both = 0, mask_differs = 0, depth_differs = 0;
  bool ok() const { return both > 0 && mask_differs * 200 <= both && depth_differs * 200 <= both; }
};

// Grazing rays (tangential contacts) may go either way (DESIGN §1): up to 0.5 % of the hit pixels
// may differ in hit/miss or by more than 1e-4 of the box size in depth.
Agreement compare(const Frame& a, const Frame& b, double box_size) {
  Agreement g;
  for (std::size_t p = 0; p < a.depth.size(); ++p) {
    const bool ha = std::isfinite(a.depth[p]), hb = std::isfinite(b.depth[p]);
    if (ha != hb) {
      ++g.mask_differs;
      continue;
    }
    if (!ha) continue;
    ++g.both;
    if (std::abs(double(a.depth[p]) - double(b.depth[p])) > 1e-4 * box_size) ++g.depth_differs;
  }
  return g;
}

// ---- the per-ray steps -------------------------------------------------------------------------

// Where a frame's time goes: each per-ray step of the renderer's tile loop (surface_kernel.h,
// trace_surface.h) timed on its own over every ray of the frame that meets the box, in ns per
// such ray. Each step reads the previous step's stored output, as the tile loop passes it on:
//   clip        the ray clipped to the box and its segment's end points (both methods)
//   ours        the composition along the segment (compose_surface.h), both forms
//   FF table    the frustum form's two table products (frustum_ray_polynomial)
//   FF splits   the segment's w-range and the two de Casteljau splits (restrict_to)
//   roots       LR81 on our polynomials, fixed 6(d+1) iterations and the tolerance mode, and
//               with fixed iterations on the frustum form's (the same polynomials up to rounding)
//               and on ours without flushing denormals (what the flushing saves)
// The steps run round-robin (timing.h), `rounds` times, under the renderer's denormal flushing.
// What the steps leave out of a frame: ray generation, the cull, the hit's gradient, shading and
// the pixel store, and the frustum form's setup.
struct StepTimes {
  double clip = 0, homogeneous = 0, tensor = 0, ff_table = 0, ff_splits = 0, roots_fixed = 0, roots_tol = 0;
  double roots_fixed_ff = 0;        // the same finder on the frustum form's polynomials
  double roots_fixed_unflushed = 0; // on ours, without flushing denormals
  long long rays = 0;
};

struct BoxRay {
  Vec3<float> db; // direction in box coordinates (surface_kernel.h)
  float ray_length;
  int r, c;
  float t0, t1, p0[3], p1[3];
};

template <int D>
StepTimes measure_steps(const SurfaceView& s, const Camera& camera, int rounds) {
  constexpr int N = 3 * D;
  if (s.degree != N || s.tensor_degree != D) throw std::logic_error("measure_steps: a surface with 3D != d");
  const cpu::FlushDenormals flush;
  const CameraFrame cam = make_camera_frame(camera);
  const ScreenBounds bounds = screen_bounds(s, cam);
  const FrustumForm form(s, cam, bounds);
  const FrustumView fv = form.view();
  Vec3<float> eye;
  for (int a = 0; a < 3; ++a) eye[a] = float((cam.eye[a] - double(s.centre[a])) * double(s.inv_half[a]));
  std::vector<BoxRay> rays;
  for (int r = bounds.row0; r < bounds.row0 + bounds.rows; ++r)
    for (int c = bounds.col0; c < bounds.col0 + bounds.cols; ++c) {
      const double ndc_x = ((c + 0.5) / cam.width * 2.0 - 1.0) * cam.scale_x;
      const double ndc_y = (1.0 - (r + 0.5) / cam.height * 2.0) * cam.scale_y;
      const Vec3<double> fd = cam.forward + ndc_x * cam.right + ndc_y * cam.up;
      const Vec3<double> dw = normalize(fd);
      BoxRay ray{{float(dw.x * s.inv_half.x), float(dw.y * s.inv_half.y), float(dw.z * s.inv_half.z)},
                 float(length(fd)), r, c, 0, 0, {}, {}};
      float t0, t1;
      if (fv.covers(r, c) && clip_to_unit_box(eye, ray.db, 0.0f, t0, t1)) rays.push_back(ray);
    }
  const std::size_t n = rays.size();
  std::vector<Bernstein<N, float>> ours(n), table(n), ff(n);
  const RootOptions<float> fixed{figure4_iterations(N), 0.0f}, tolerance{figure4_iterations(N), 1e-6f};
  double sink = 0; // keeps the root finding from being optimised away
  const auto roots = [&](const std::vector<Bernstein<N, float>>& g, const RootOptions<float>& opt) {
    for (std::size_t i = 0; i < n; ++i)
      sink += find_first_root_on<RootFinder::kLR81>(g[i], rays[i].t0, rays[i].t1, opt).s;
  };
  const std::vector<std::function<void()>> steps{
      [&] { // clip
        for (BoxRay& q : rays) {
          clip_to_unit_box(eye, q.db, 0.0f, q.t0, q.t1);
          for (int a = 0; a < 3; ++a) {
            q.p0[a] = detail::clamp_unit(eye[a] + q.t0 * q.db[a]);
            q.p1[a] = detail::clamp_unit(eye[a] + q.t1 * q.db[a]);
          }
        }
      },
      [&] {
        for (std::size_t i = 0; i < n; ++i) ours[i] = unscale(compose_tensor<D, float>(s, rays[i].p0, rays[i].p1));
      },
      [&] { // last of the two forms: the roots below read its polynomials
        for (std::size_t i = 0; i < n; ++i)
          ours[i] = unscale(compose_homogeneous<N, D, float>(s, rays[i].p0, rays[i].p1));
      },
      [&] {
        for (std::size_t i = 0; i < n; ++i) table[i] = frustum_ray_polynomial<N>(fv, rays[i].r, rays[i].c);
      },
      [&] { // as SurfaceFrustumMethod::trace
        for (std::size_t i = 0; i < n; ++i) {
          const BoxRay& q = rays[i];
          const float inv_depth = 1.0f / (q.ray_length * (fv.z_far - fv.z_near));
          const float w0 = detail::clamp_range((q.t0 - fv.z_near * q.ray_length) * inv_depth, 0.0f, 1.0f);
          const float w1 = detail::clamp_range((q.t1 - fv.z_near * q.ray_length) * inv_depth, w0, 1.0f);
          ff[i] = restrict_to(table[i], w0, w1);
        }
      },
      [&] { roots(ours, fixed); },
      [&] { roots(ours, tolerance); },
      [&] { roots(ff, fixed); },
      [&] { // as the first, with gradual underflow (the default floating-point environment)
#ifdef WAVEISO_HAS_MXCSR
        const unsigned flushing = _mm_getcsr();
        _mm_setcsr(flushing & ~(cpu::FlushDenormals::kFlushToZero | cpu::FlushDenormals::kDenormalsAreZero));
        roots(ours, fixed);
        _mm_setcsr(flushing);
#else
        roots(ours, fixed);
#endif
      },
  };
  const std::vector<double> ns = median_pass_ns(steps, TimingOptions{1, rounds});
  do_not_optimize(&sink);
  std::vector<double> per_ray(ns.size());
  for (std::size_t k = 0; k < ns.size(); ++k) per_ray[k] = ns[k] / double(n);
  return {per_ray[0], per_ray[2], per_ray[1], per_ray[3], per_ray[4], per_ray[5], per_ray[6], per_ray[7], per_ray[8], (long long)n};
}

StepTimes measure_steps(const SurfaceView& s, const Camera& camera, int rounds) {
  switch (s.tensor_degree) {
  case 1: return measure_steps<1>(s, camera, rounds);
  case 2: return measure_steps<2>(s, camera, rounds);
  case 3: return measure_steps<3>(s, camera, rounds);
  default: throw std::logic_error("measure_steps: tensor degree above 3");
  }
}

// ---- the run -----------------------------------------------------------------------------------

struct Variant {
  std::string name;
  SurfaceSettings settings;
};

int run(int argc, char** argv) {
  int threads = 1;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = std::atoi(argv[++i]);
    else rest.push_back(argv[i]);
  }
  const BenchOptions opt = parse_options(int(rest.size()), rest.data(), "surface");
  const std::vector<int> sizes = opt.quick ? std::vector<int>{64, 128} : std::vector<int>{256, 512, 768, 1024};
  const int warmup = 1, repetitions = opt.quick ? 1 : 15;
  CpuSurfaceRenderer renderer(threads);
  print_context("Figure 4: single algebraic surfaces, our method vs the frustum form [RS08]",
                "none (polynomials of the paper's Figure 4)");
  std::cout << "threads: " << renderer.threads() << "\n";

  Json results = Json::array();
  bool all_ok = true;
  const std::vector<Example> examples = figure4();
  const int step_size = sizes[sizes.size() / 2];
  std::vector<std::array<double, 2>> step_frames(examples.size()); // fixed mode at step_size: ours (auto), FF
  for (const bool tolerance_mode : {false, true}) {
    const std::vector<int> run_sizes = tolerance_mode ? std::vector<int>{sizes[sizes.size() / 2]} : sizes;
    Table table{tolerance_mode ? "Tolerance mode (1e-6 of the segment) instead of fixed iterations: ms per frame"
                               : "Time per frame in ms (6(d+1) LR81 iterations, as the paper configured both)",
                {"surface", "d", "viewport", "ours (auto)", "ours homogeneous", "ours tensor", "frustum form", "of which setup",
                 "FF / ours", "hits", "box rays"},
                {}};
    for (std::size_t ei = 0; ei < examples.size(); ++ei) {
      const Example& e = examples[ei];
      const AlgebraicSurface surface = e.surface();
      const int d = surface.degree();
      std::vector<Variant> variants(4);
      variants[0].name = "auto";
      variants[1].name = "homogeneous";
      variants[1].settings.composition = SurfaceComposition::kHomogeneous;
      variants[2].name = "tensor";
      variants[2].settings.composition = SurfaceComposition::kTensor;
      variants[3].name = "frustum";
      variants[3].settings.method = SurfaceMethod::kFrustum;
      for (Variant& v : variants) v.settings.tolerance = tolerance_mode ? 1e-6f : 0.0f;

      for (const int size : run_sizes) {
        const Camera camera = framing(e.half, size);
        // validate: our method (every composition) against the frustum form
        const SurfaceFrame ff = renderer.render(surface, camera, variants[3].settings);
        Json agreement = Json::object();
        for (int v = 0; v < 3; ++v) {
          const SurfaceFrame ours = renderer.render(surface, camera, variants[v].settings);
          const Agreement g = compare(ours.frame, ff.frame, 2 * e.half);
          agreement.set(variants[v].name, Json::object().set("hit_pixels", double(g.both))
                                              .set("mask_differs", double(g.mask_differs))
                                              .set("depth_differs", double(g.depth_differs)));
          if (!g.ok()) {
            std::cerr << "VALIDATION FAILED: " << e.label << " " << size << "² ours " << variants[v].name
                      << " vs frustum form: " << g.both << " hit pixels, " << g.mask_differs << " differ in hit/miss, "
                      << g.depth_differs << " in depth\n";
            all_ok = false;
          }
        }
        // time: every variant, round-robin (warm-up first), the medians of the frames' own times
        std::vector<std::vector<double>> runs(variants.size()), setups(variants.size());
        for (int rep = -warmup; rep < repetitions; ++rep)
          for (std::size_t v = 0; v < variants.size(); ++v) {
            const SurfaceFrame f = renderer.render(surface, camera, variants[v].settings);
            if (rep < 0) continue;
            runs[v].push_back(f.frame.render_ms);
            setups[v].push_back(f.setup_ms);
          }
        const auto median_of = [](std::vector<double> r) {
          std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(r.size() / 2), r.end());
          return r[r.size() / 2];
        };
        std::vector<double> median(variants.size()), setup(variants.size());
        for (std::size_t v = 0; v < variants.size(); ++v) {
          median[v] = median_of(runs[v]);
          setup[v] = median_of(setups[v]);
        }
        const double speedup = median[3] / median[0];
        if (!tolerance_mode && size == step_size) step_frames[ei] = {median[0], median[3]};
        table.rows.push_back({std::string(e.label) + " " + e.formula, fmt_int(d), std::to_string(size) + "²",
                              fmt(median[0]), fmt(median[1]), fmt(median[2]), fmt(median[3]), fmt(setup[3], 2),
                              fmt(speedup, 3), fmt_int(ff.frame.hits), fmt_int(ff.box_rays)});
        Json jr = Json::object()
                      .set("surface", e.label).set("formula", e.formula).set("degree", d).set("viewport", size)
                      .set("mode", tolerance_mode ? "tolerance 1e-6" : "6(d+1) iterations")
                      .set("iterations", tolerance_mode ? 0 : figure4_iterations(d))
                      .set("hits", double(ff.frame.hits)).set("box_rays", double(ff.box_rays))
                      .set("agreement", agreement);
        Json jm = Json::object();
        for (std::size_t v = 0; v < variants.size(); ++v) jm.set(variants[v].name, median[v]);
        jr.set("median_ms", jm).set("frustum_setup_ms", setup[3]).set("frustum_over_ours_auto", speedup);
        results.push(jr);
      }
    }
    table.print();
  }

  Table steps{"Per-ray steps at " + std::to_string(step_size) + "² in ns per box ray (1 thread), and the frame per box ray",
              {"surface", "d", "box rays", "clip", "ours homogeneous", "ours tensor", "FF table", "FF splits",
               "roots 6(d+1)", "roots tol 1e-6", "roots 6(d+1) on FF's", "roots 6(d+1) unflushed", "frame ours (auto)", "frame FF"},
              {}};
  Json step_results = Json::array();
  for (std::size_t ei = 0; ei < examples.size(); ++ei) {
    const Example& e = examples[ei];
    const AlgebraicSurface surface = e.surface();
    const StepTimes t = measure_steps(surface.view(), framing(e.half, step_size), opt.quick ? 3 : 9);
    const double ours_frame = step_frames[ei][0] * 1e6 / double(t.rays), ff_frame = step_frames[ei][1] * 1e6 / double(t.rays);
    steps.rows.push_back({e.label, fmt_int(surface.degree()), fmt_int(t.rays), fmt(t.clip), fmt(t.homogeneous),
                          fmt(t.tensor), fmt(t.ff_table), fmt(t.ff_splits), fmt(t.roots_fixed), fmt(t.roots_tol),
                          fmt(t.roots_fixed_ff), fmt(t.roots_fixed_unflushed), fmt(ours_frame), fmt(ff_frame)});
    step_results.push(Json::object().set("surface", e.label).set("degree", surface.degree()).set("viewport", step_size)
                          .set("box_rays", double(t.rays)).set("clip_ns", t.clip).set("ours_homogeneous_ns", t.homogeneous)
                          .set("ours_tensor_ns", t.tensor).set("ff_table_ns", t.ff_table).set("ff_splits_ns", t.ff_splits)
                          .set("roots_fixed_ns", t.roots_fixed).set("roots_tolerance_ns", t.roots_tol)
                          .set("roots_fixed_on_ff_ns", t.roots_fixed_ff)
                          .set("roots_fixed_unflushed_ns", t.roots_fixed_unflushed)
                          .set("frame_ours_auto_ns", ours_frame).set("frame_ff_ns", ff_frame));
  }
  steps.print();
  Json root = Json::object().set("machine", machine_json()).set("threads", renderer.threads())
                  .set("repetitions", repetitions).set("results", results).set("steps", step_results);
  write_json(opt.json_path, root);
  if (!all_ok) {
    std::cerr << "surface_bench: our method and the frustum form disagree (see above)\n";
    return 1;
  }
  return 0;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::run(argc, argv); }
