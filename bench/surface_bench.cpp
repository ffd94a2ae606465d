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
// tensor for these surfaces, where 3D = d), and the frustum form's setup. A second table repeats the
// comparison at one viewport with the finders' tolerance mode (1e-6 of the segment) instead of
// the fixed iterations.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "../src/cpu/surface_render.h"
#include "cli.h"
#include "report.h"

namespace waveiso::bench {
namespace {

struct Example {
  const char* label;
  const char* formula;
  std::vector<double> c; // dense c[i][j][k]
  int shape[3];
  double half; // the box is [-half, half]^3 (the examples of python/waveiso/surface_examples.py)
};

// term list -> dense coefficients
Example example(const char* label, const char* formula, std::vector<std::array<double, 4>> terms, double half) {
  Example e{label, formula, {}, {1, 1, 1}, half};
  for (const auto& t : terms)
    for (int a = 0; a < 3; ++a) e.shape[a] = std::max(e.shape[a], int(t[a + 1]) + 1);
  e.c.assign(std::size_t(e.shape[0]) * e.shape[1] * e.shape[2], 0.0);
  for (const auto& t : terms) {
    const std::size_t i = std::size_t(t[1]), j = std::size_t(t[2]), k = std::size_t(t[3]);
    e.c[(i * std::size_t(e.shape[1]) + j) * std::size_t(e.shape[2]) + k] += t[0];
  }
  return e;
}

std::vector<Example> figure4() {
  return {
      example("(a)", "x + y + z + xyz - 1",
              {{1, 1, 0, 0}, {1, 0, 1, 0}, {1, 0, 0, 1}, {1, 1, 1, 1}, {-1, 0, 0, 0}}, 2.0),
      example("(b)", "4(x²+y²+z²) + 16xyz + (xyz)² - 1",
              {{4, 2, 0, 0}, {4, 0, 2, 0}, {4, 0, 0, 2}, {16, 1, 1, 1}, {1, 2, 2, 2}, {-1, 0, 0, 0}}, 1.5),
      example("(c)", "x²+y²+z² - (xyz)³ - x²y - 1",
              {{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 3, 3, 3}, {-1, 2, 1, 0}, {-1, 0, 0, 0}}, 1.5),
  };
}

// Camera.framing's default view (python/waveiso/render.py): the box centre from the front,
// right and above, z up, fov 30, at the distance where the bounding sphere fits the image.
Camera framing(double half, int size) {
  const double pi = 3.14159265358979323846, fov = 30.0;
  const Vec3<double> dir = normalize(Vec3<double>{0.47, -0.67, 0.5});
  const double radius = half * std::sqrt(3.0), dist = radius / std::sin(fov * pi / 360.0);
  return Camera{dist * dir, {0, 0, 0}, {0, 0, 1}, fov, size, size};
}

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
  const int warmup = 1, repetitions = opt.quick ? 1 : 5;
  CpuSurfaceRenderer renderer(threads);
  print_context("Figure 4: single algebraic surfaces, our method vs the frustum form [RS08]",
                "none (polynomials of the paper's Figure 4)");
  std::cout << "threads: " << renderer.threads() << "\n";

  Json results = Json::array();
  bool all_ok = true;
  for (const bool tolerance_mode : {false, true}) {
    const std::vector<int> run_sizes = tolerance_mode ? std::vector<int>{sizes[sizes.size() / 2]} : sizes;
    Table table{tolerance_mode ? "Tolerance mode (1e-6 of the segment) instead of fixed iterations: ms per frame"
                               : "Time per frame in ms (6(d+1) LR81 iterations, as the paper configured both)",
                {"surface", "d", "viewport", "ours (auto)", "ours homogeneous", "ours tensor", "frustum form", "of which setup",
                 "FF / ours", "hits", "box rays"},
                {}};
    for (const Example& e : figure4()) {
      const AlgebraicSurface surface(e.c.data(), e.shape, {-e.half, -e.half, -e.half}, {e.half, e.half, e.half});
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
  Json root = Json::object().set("machine", machine_json()).set("threads", renderer.threads())
                  .set("repetitions", repetitions).set("results", results);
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
