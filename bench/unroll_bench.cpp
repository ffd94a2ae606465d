// The unrolling factor of the paper's §3.6 on this CPU: time(dynamic loops) / time(templated) for
// composition (SB2) and subsequent root finding (LR81), per degree; the paper reports 81x for the
// tri-cubic case on a GTX 285.
//
// Both variants (dynamic_loops.h) run on the same pre-transformed (scaled Bernstein) active cells
// of a real volume with random segments, and must agree: the same composition arithmetic (checked
// with the op-counting scalar) and the same roots (checked on every cell).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cell_samples.h"
#include "cli.h"
#include "convert.h"
#include "dynamic_loops.h"
#include "op_count.h"
#include "report.h"
#include "rng.h"
#include "timing.h"

namespace waveiso::bench {
namespace {

constexpr int kIterations = 5; // LR81 iterations, the core's default (3-7 by degree in the paper)

// Read at run time, so that the compiler cannot specialise the dynamic variant on its value.
volatile int g_runtime_degree = 0;
volatile int g_runtime_iterations = kIterations;

template <class T, int D>
dynamic::Cell<T> to_dynamic(const ScaledBernsteinCell<D, T>& cell) {
  dynamic::Cell<T> out{};
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) out.c[i][j][k] = cell.c[i][j][k];
  return out;
}

template <int D>
WAVEISO_BENCH_KERNEL void templated_kernel(const ScaledBernsteinCell<D, float>* cells,
                                           const CellSegment<float>* segs, float shift,
                                           const RootOptions<float>& opt, RootResult<float>* out,
                                           std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = templated_pipeline(cells[i], segs[i], shift, opt);
}

WAVEISO_BENCH_KERNEL void dynamic_kernel(int degree, const dynamic::Cell<float>* cells,
                                         const CellSegment<float>* segs, float shift,
                                         int iterations, RootResult<float>* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    out[i] = dynamic::dynamic_pipeline(degree, cells[i], segs[i], shift, iterations);
}

struct DegreeResult {
  int degree = 0;
  std::size_t cells = 0;
  double ns_templated = 0.0, ns_dynamic = 0.0;
  std::size_t hits = 0, mismatches = 0;
  OpTally ops_templated, ops_dynamic; // of the SB2 composition
};

template <int D>
DegreeResult run_degree(const Volume& vol, const BenchOptions& opt) {
  Rng rng(0xd1a0000u + static_cast<unsigned>(D));
  const std::vector<CellSample<D>> pool = active_samples<D>(vol, opt.quick ? 512 : 4096, rng);
  const std::size_t n = pool.size();
  std::vector<ScaledBernsteinCell<D, float>> cells(n);
  std::vector<dynamic::Cell<float>> dcells(n);
  std::vector<CellSegment<float>> segs(n);
  for (std::size_t i = 0; i < n; ++i) {
    cells[i] = to_scaled_bernstein(pool[i].cell);
    dcells[i] = to_dynamic(cells[i]);
    segs[i] = pool[i].seg;
  }
  const float shift = vol.iso * static_cast<float>(kCellScale3<D>);
  const RootOptions<float> ropt{kIterations, 0.0f};
  const TimingOptions topt = opt.quick ? TimingOptions{1, 3} : TimingOptions{3, 31};

  DegreeResult r;
  r.degree = D;
  r.cells = n;
  std::vector<RootResult<float>> out_t(n), out_d(n);
  g_runtime_degree = D;
  const std::vector<double> ns = median_pass_ns(
      {[&] {
         templated_kernel<D>(cells.data(), segs.data(), shift, ropt, out_t.data(), n);
         do_not_optimize(out_t.data());
       },
       [&] {
         dynamic_kernel(g_runtime_degree, dcells.data(), segs.data(), shift, g_runtime_iterations,
                        out_d.data(), n);
         do_not_optimize(out_d.data());
       }},
      topt);
  r.ns_templated = ns[0] / static_cast<double>(n);
  r.ns_dynamic = ns[1] / static_cast<double>(n);

  // Same roots. Compilers may contract a*b+c into an FMA differently in the two variants, so the
  // roots are compared to a tolerance rather than bit for bit.
  for (std::size_t i = 0; i < n; ++i) {
    if (out_t[i].hit()) ++r.hits;
    if (out_t[i].status != out_d[i].status ||
        (out_t[i].hit() && std::abs(out_t[i].s - out_d[i].s) > 1e-5f))
      ++r.mismatches;
  }
  // Same arithmetic in the composition (the bulk of the work; the root finders' equivalence is the
  // identical roots above).
  const auto counted = [](float x) { return Counted::input(x); };
  const auto cell = map_cell<Counted>(cells[0], counted);
  const auto dcell = to_dynamic(cell);
  const auto seg = map_segment<Counted>(segs[0], counted);
  r.ops_templated = count_ops([&] { (void)compose_scaled_bernstein<2>(cell, seg); });
  r.ops_dynamic = count_ops([&] {
    dynamic::Coeffs<Counted> f;
    dynamic::compose_sb2(D, dcell, seg, f);
  });
  return r;
}

bool same_ops(const OpTally& a, const OpTally& b) {
  return a.add == b.add && a.mul == b.mul && a.div == b.div && a.cmp == b.cmp;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) {
  using namespace waveiso;
  using namespace waveiso::bench;
  const BenchOptions opt = parse_options(argc, argv, "unroll");
  const Volume vol = load_bench_volume(opt.data_dir);
  print_context("Unrolling factor (paper 3.6): SB2 composition + LR81, dynamic loops vs templated",
                vol.name + ", isovalue " + fmt(vol.iso, 6));
  std::cout << "LR81 iterations: " << kIterations << (opt.quick ? "\nmode: --quick (noisy)" : "")
            << '\n';

  const DegreeResult all[] = {run_degree<1>(vol, opt), run_degree<2>(vol, opt),
                              run_degree<3>(vol, opt)};

  Table t{"Time per cell, ns (this CPU, 1 thread); factor = dynamic / templated",
          {"D", "templated ns", "dynamic ns", "factor", "paper factor (GTX 285)", "hits",
           "SB2 mul+add (both)"},
          {}};
  Json results = Json::array();
  for (const DegreeResult& r : all) {
    // Benchmarks validate (STYLE B8): the variants must compute the same thing.
    if (r.mismatches * 1000 > r.cells || !same_ops(r.ops_templated, r.ops_dynamic)) {
      std::cerr << "FAILED (D = " << r.degree << "): " << r.mismatches << " differing roots; ops "
                << r.ops_templated.mul << "/" << r.ops_templated.add << " templated vs "
                << r.ops_dynamic.mul << "/" << r.ops_dynamic.add << " dynamic\n";
      return 1;
    }
    const double factor = r.ns_dynamic / r.ns_templated;
    t.rows.push_back({std::to_string(r.degree), fmt(r.ns_templated), fmt(r.ns_dynamic), fmt(factor),
                      r.degree == 3 ? "81" : "-", fmt_int(static_cast<long long>(r.hits)),
                      fmt_int(r.ops_templated.mul + r.ops_templated.add)});
    results.push(Json::object()
                     .set("degree", r.degree)
                     .set("ns_per_cell_templated", r.ns_templated)
                     .set("ns_per_cell_dynamic", r.ns_dynamic)
                     .set("factor", factor)
                     .set("hits", r.hits)
                     .set("root_mismatches", r.mismatches)
                     .set("ops_mul", r.ops_templated.mul)
                     .set("ops_add", r.ops_templated.add));
  }
  t.print();
  write_json(opt.json_path, volume_record("unroll factor (paper 3.6)", vol)
                                .set("lr81_iterations", kIterations)
                                .set("quick", opt.quick)
                                .set("results", results));
  return 0;
}
