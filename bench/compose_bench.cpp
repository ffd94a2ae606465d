// Table 1 of the paper on this CPU: composition of a cell's trivariate polynomial with a ray
// segment, (f ∘ r)(s), by the five methods naive, PF, SB0, SB1, SB2 (paper §3.2), for D = 1, 2, 3.
//
// Per method and degree:
//   ops    mul and add of the composition alone, counted by instantiating it with the
//          op-counting scalar (op_count.h); the basis transform from B-spline coefficients and the
//          conversion of the result to Bernstein form are counted separately.
//   time   ns per cell on active cells of a real volume with random segments, each call on a
//          different cell; relative to the slowest method of the degree (the paper's convention).
//   MSE    float32 against the exact composition of the same float inputs (reference.h), both in
//          standard Bernstein form, each coefficient's error divided by the reference's largest
//          coefficient magnitude, squared, averaged; printed in units of 1e-12 (paper's scale).
// Registers and machine-code operation counts come from bench/machine_code.py (CUDA).
#include <algorithm>
#include <array>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "compose_bench.h"
#include "report.h"

namespace waveiso::bench {
namespace {

template <int D>
Results run_degree(const Volume& vol, const BenchOptions& opt) {
  const std::size_t pool_size = opt.quick ? 512 : 4096;
  const std::size_t error_cases = opt.quick ? 50 : 1000;
  const TimingOptions topt = opt.quick ? TimingOptions{1, 3} : TimingOptions{2, 21};
  Rng rng(0x5eed0000u + static_cast<unsigned>(D));
  const std::vector<CellSample<D>> pool = active_samples<D>(vol, pool_size, rng);

  Results res{};
  count_ops_all<D>(pool[0], res);
  time_all<D>(pool, vol.iso, topt, res);
  if (!measure_errors<D>(pool, error_cases, rng, res)) {
    std::cerr << "FAILED: the exact references by SB2 and by PF differ (D = " << D << ")\n";
    std::exit(1);
  }
  // Benchmarks validate (STYLE B8): a method that is not a correct composition is an error.
  for (const Composition c : kMethods) {
    const MethodResult& r = res[index_of(c)];
    const double worst =
        std::max({r.err_random.max_abs, r.err_volume.max_abs, r.err_pipeline.max_abs});
    if (!(worst < 1e-3) || r.ops.compose.div != 0) {
      std::cerr << "FAILED: " << method_name(c) << " (D = " << D << "): max relative error "
                << worst << ", " << r.ops.compose.div << " divisions\n";
      std::exit(1);
    }
  }
  return res;
}

Json tally_json(const OpTally& t) {
  return Json::object().set("mul", t.mul).set("add", t.add).set("div", t.div).set("cmp", t.cmp);
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) {
  using namespace waveiso;
  using namespace waveiso::bench;
  const BenchOptions opt = parse_options(argc, argv, "compose");
  const Volume vol = load_bench_volume(opt.data_dir);
  print_context("Table 1: composition (f o r)(s)", vol.name + ", isovalue " + fmt(vol.iso, 6));
  std::cout << "reference: " << kExactName << (opt.quick ? "\nmode: --quick (noisy)" : "") << '\n';

  const std::array<Results, 3> all = {run_degree<1>(vol, opt), run_degree<2>(vol, opt),
                                      run_degree<3>(vol, opt)};
  const Results& d3 = all[2];

  Table headline{"Table 1, D = 3 (tri-cubic, degree 9): paper (GTX 285) beside this CPU",
                 {"", "naive", "PF", "SB0", "SB1", "SB2"},
                 {}};
  const auto row = [&](const std::string& label, auto value) {
    std::vector<std::string> r{label};
    for (const Composition c : kMethods) r.push_back(value(c));
    headline.rows.push_back(r);
  };
  row("mul, paper", [](Composition c) { return fmt_int(paper_table1(c).mul); });
  row("mul, op count", [&](Composition c) { return fmt_int(d3[index_of(c)].ops.compose.mul); });
  row("add, paper", [](Composition c) { return fmt_int(paper_table1(c).add); });
  row("add, op count", [&](Composition c) { return fmt_int(d3[index_of(c)].ops.compose.add); });
  row("time, paper", [](Composition c) { return fmt(paper_table1(c).time, 2); });
  row("time, this CPU", [&](Composition c) { return fmt(d3[index_of(c)].rel_compose, 2); });
  row("MSE, paper", [](Composition c) { return fmt(paper_table1(c).mse, 3); });
  row("MSE, random data",
      [&](Composition c) { return fmt(d3[index_of(c)].err_random.mse_e12(), 3); });
  row("MSE, volume cells",
      [&](Composition c) { return fmt(d3[index_of(c)].err_volume.mse_e12(), 3); });
  headline.print();

  Table ops{"Operation counts (op-counting scalar): composition alone (Table 1) | basis transform "
            "from B-spline coefficients | conversion of the result to Bernstein form",
            {"D", "method", "compose mul", "compose add", "transform mul", "transform add",
             "to Bernstein mul", "to Bernstein add"},
            {}};
  Table times{"Time per cell on this CPU, 1 thread: composition alone (Table 1), and the full "
              "path transform + compose + to Bernstein - iso; rel = relative to the slowest method",
              {"D", "method", "compose ns", "compose rel", "full ns", "full rel"},
              {}};
  Table errors{"MSE x 1e12 in float32, Bernstein coefficients relative to the largest reference "
               "coefficient: composition alone on random data and on volume cells, and the full "
               "float path on volume cells",
               {"D", "method", "random", "volume", "full path (volume)", "max rel err (volume)"},
               {}};
  Json results = Json::array();
  for (int d = 1; d <= 3; ++d) {
    for (const Composition c : kMethods) {
      const MethodResult& r = all[static_cast<std::size_t>(d - 1)][index_of(c)];
      const std::string ds = std::to_string(d), name = method_name(c);
      ops.rows.push_back({ds, name, fmt_int(r.ops.compose.mul), fmt_int(r.ops.compose.add),
                          fmt_int(r.ops.transform.mul), fmt_int(r.ops.transform.add),
                          fmt_int(r.ops.to_bernstein.mul), fmt_int(r.ops.to_bernstein.add)});
      times.rows.push_back(
          {ds, name, fmt(r.ns_compose), fmt(r.rel_compose), fmt(r.ns_full), fmt(r.rel_full)});
      errors.rows.push_back({ds, name, fmt(r.err_random.mse_e12()), fmt(r.err_volume.mse_e12()),
                             fmt(r.err_pipeline.mse_e12()), fmt(r.err_volume.max_abs)});
      results.push(Json::object()
                       .set("degree", d)
                       .set("method", name)
                       .set("ops_compose", tally_json(r.ops.compose))
                       .set("ops_transform", tally_json(r.ops.transform))
                       .set("ops_to_bernstein", tally_json(r.ops.to_bernstein))
                       .set("ns_per_cell_compose", r.ns_compose)
                       .set("time_rel_compose", r.rel_compose)
                       .set("ns_per_cell_full", r.ns_full)
                       .set("time_rel_full", r.rel_full)
                       .set("mse_e12_random", r.err_random.mse_e12())
                       .set("mse_e12_volume", r.err_volume.mse_e12())
                       .set("mse_e12_full_path", r.err_pipeline.mse_e12())
                       .set("max_rel_err_random", r.err_random.max_abs)
                       .set("max_rel_err_volume", r.err_volume.max_abs)
                       .set("max_rel_err_full_path", r.err_pipeline.max_abs));
    }
  }
  ops.print();
  times.print();
  errors.print();

  write_json(opt.json_path, volume_record("compose (Table 1)", vol)
                                .set("reference", kExactName)
                                .set("quick", opt.quick)
                                .set("results", results));
  return 0;
}
