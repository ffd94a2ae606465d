// Table 2 of the paper on this CPU: the first-root finders LR81, MR07, RF and Sturm (paper §3.3)
// on degree-9 polynomials, for iteration counts 3 to 7.
//
// Two workloads: active tri-cubic cells of a real volume with random segments, composed by SB2 in
// float, minus the isovalue: g = kCellScale3 · (f(s) - iso), what a renderer hands the finder; and
// random polynomial data (random B-spline coefficients). Only polynomials with a root in [0, 1]
// are kept (by the exact reference), so every call has a right answer. The reference root is that
// of the very float g the finders get (reference.h: exact rational subdivision, to within 2^-51),
// so the errors are the finders' alone.
//   time     ns per polynomial, each call on a different polynomial; relative to the slowest
//            finder at the same iteration count (the paper's "relative to worst").
//   MSE      mean of (s - s_ref)^2 over hits: the error relative to the search interval [0, 1].
//   max err  max |s - s_ref|, absolute and relative to the worst finder.
//   misses   a root exists but the finder reported none.
// Registers and stack frames of the finders come from bench/machine_code.py.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cell_samples.h"
#include "cli.h"
#include "convert.h"
#include "reference.h"
#include "report.h"
#include "rng.h"
#include "timing.h"
#include "waveiso/roots/first_root.h"

namespace waveiso::bench {
namespace {

constexpr int kDegree = 9; // tri-cubic cells
using Poly = Bernstein<kDegree, float>;
constexpr int kMinIterations = 3, kMaxIterations = 7;
constexpr std::size_t kIterationCounts = kMaxIterations - kMinIterations + 1;

// The four finders of Table 2, and Sturm once more with its sequence in float as the paper ran it
// (the core accumulates it in double by default: roots/sturm.h).
enum class Finder { kLR81, kMR07, kRF, kSturm, kSturmFloat };
constexpr Finder kFinders[] = {Finder::kLR81, Finder::kMR07, Finder::kRF, Finder::kSturm,
                               Finder::kSturmFloat};

constexpr const char* finder_name(Finder f) {
  switch (f) {
  case Finder::kLR81: return "LR81";
  case Finder::kMR07: return "MR07";
  case Finder::kRF: return "RF";
  case Finder::kSturm: return "Sturm";
  case Finder::kSturmFloat: return "Sturm f32";
  }
  return "?";
}

template <Finder F>
RootResult<float> find_root(const Poly& g, const RootOptions<float>& opt) {
  if constexpr (F == Finder::kLR81) return find_first_root<RootFinder::kLR81>(g, opt);
  else if constexpr (F == Finder::kMR07) return find_first_root<RootFinder::kMR07>(g, opt);
  else if constexpr (F == Finder::kRF) return find_first_root<RootFinder::kRegulaFalsi>(g, opt);
  else if constexpr (F == Finder::kSturm) return find_first_root<RootFinder::kSturm>(g, opt);
  else return find_first_root_sturm<kDegree, float, float>(g, opt);
}

template <class F>
void for_each_finder(F&& f) {
  f.template operator()<Finder::kLR81>();
  f.template operator()<Finder::kMR07>();
  f.template operator()<Finder::kRF>();
  f.template operator()<Finder::kSturm>();
  f.template operator()<Finder::kSturmFloat>();
}

// Table 2 of the paper (GTX 285; "only a few iterations" i, not stated). Its Sturm ran in float.
struct PaperTable2 {
  double time, mse, max_err;
};

constexpr PaperTable2 paper_table2(Finder f) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  switch (f) {
  case Finder::kLR81: return {0.076, 0.003, 0.66};
  case Finder::kMR07: return {1.0, 0.034, 0.85};
  case Finder::kRF: return {0.062, 0.016, 0.99};
  case Finder::kSturm: return {kNone, kNone, kNone};
  case Finder::kSturmFloat: return {0.077, 0.003, 1.0};
  }
  return {};
}

struct Workload {
  std::string name;
  std::vector<Poly> polys;
  std::vector<double> roots;  // reference first root of each polynomial
  std::size_t candidates = 0; // polynomials looked at to find them
};

// `count` polynomials with a root, drawn from next_poly().
template <class Next>
Workload make_workload(std::string name, std::size_t count, Next next_poly) {
  Workload w{std::move(name), {}, {}, 0};
  while (w.polys.size() < count) {
    const Poly g = next_poly();
    ++w.candidates;
    if (const auto r = reference_first_root(map_poly<Exact>(g, to_exact))) {
      w.polys.push_back(g);
      w.roots.push_back(*r);
    }
  }
  return w;
}

// What a renderer hands the finder: active tri-cubic cells of the volume, random segments.
Workload volume_workload(const Volume& vol, std::size_t count, Rng& rng) {
  std::vector<CellSample<3>> batch;
  std::size_t next = 0;
  return make_workload("volume cells", count, [&] {
    if (next == batch.size()) {
      batch = active_samples<3>(vol, 256, rng);
      next = 0;
    }
    const CellSample<3>& s = batch[next++];
    return compose_bernstein<Composition::kSB2>(s.cell, s.seg, vol.iso);
  });
}

// Random polynomial data: tri-cubic cells with B-spline coefficients uniform in [-1, 1], random
// segments, isovalue 0. Rougher than real data: more roots per segment, worse first guesses.
Workload random_workload(std::size_t count, Rng& rng) {
  return make_workload("random polynomials", count, [&] {
    BSplineCell<3, float> cell{};
    for (auto& plane : cell.c)
      for (auto& line : plane)
        for (float& c : line) c = static_cast<float>(rng.uniform(-1.0, 1.0));
    return compose_bernstein<Composition::kSB2>(cell, random_segment(rng), 0.0f);
  });
}

// An independent second opinion on the reference: LR81 in long double to a tolerance of 1e-15.
struct CrossCheck {
  double max_diff = 0.0;
  std::size_t above_1e9 = 0, misses = 0;
};

CrossCheck cross_check(const Workload& w) {
  CrossCheck c;
  const RootOptions<long double> opt{0, 1e-15L};
  for (std::size_t k = 0; k < w.polys.size(); ++k) {
    const auto g =
        map_poly<long double>(w.polys[k], [](float x) { return static_cast<long double>(x); });
    const RootResult<long double> r = find_first_root_lr81(g, opt);
    if (!r.hit()) {
      ++c.misses;
      continue;
    }
    const double d = std::abs(static_cast<double>(r.s) - w.roots[k]);
    c.max_diff = std::max(c.max_diff, d);
    if (d > 1e-9) ++c.above_1e9;
  }
  return c;
}

struct Cell {
  double ns = 0.0, rel_time = 0.0;
  double mse = 0.0, max_err = 0.0, rel_max_err = 0.0;
  std::size_t misses = 0;
};

using Grid = std::array<std::array<Cell, std::size(kFinders)>, kIterationCounts>; // [i - 3][finder]

template <Finder F>
WAVEISO_BENCH_KERNEL void root_kernel(const Poly* polys, const RootOptions<float>& opt,
                                      RootResult<float>* out, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) out[k] = find_root<F>(polys[k], opt);
}

Grid run_finders(const Workload& w, const TimingOptions& topt) {
  const std::size_t n = w.polys.size();
  // One pass per (finder, iteration count), in kFinders order, each with its own results.
  std::vector<std::vector<RootResult<float>>> outs;
  outs.reserve(std::size(kFinders) * kIterationCounts); // never reallocated: passes refer into it
  std::vector<std::function<void()>> passes;
  for_each_finder([&]<Finder F>() {
    for (int it = kMinIterations; it <= kMaxIterations; ++it) {
      auto& out = outs.emplace_back(n);
      passes.push_back([&w, &out, n, opt = RootOptions<float>{it, 0.0f}] {
        root_kernel<F>(w.polys.data(), opt, out.data(), n);
        do_not_optimize(out.data());
      });
    }
  });
  const std::vector<double> ns = median_pass_ns(passes, topt);

  Grid grid{};
  for (std::size_t f = 0; f < std::size(kFinders); ++f) {
    for (std::size_t i = 0; i < kIterationCounts; ++i) {
      const std::size_t p = f * kIterationCounts + i;
      Cell& c = grid[i][f];
      c.ns = ns[p] / static_cast<double>(n);
      double sum_sq = 0.0;
      std::size_t hits = 0;
      for (std::size_t k = 0; k < n; ++k) {
        if (!outs[p][k].hit()) {
          ++c.misses;
          continue;
        }
        const double e = static_cast<double>(outs[p][k].s) - w.roots[k];
        sum_sq += e * e;
        c.max_err = std::max(c.max_err, std::abs(e));
        ++hits;
      }
      c.mse = hits ? sum_sq / static_cast<double>(hits) : 0.0;
    }
  }
  for (auto& row : grid) {
    double worst_ns = 0.0, worst_err = 0.0;
    for (const Cell& c : row) {
      worst_ns = std::max(worst_ns, c.ns);
      worst_err = std::max(worst_err, c.max_err);
    }
    for (Cell& c : row) {
      c.rel_time = c.ns / worst_ns;
      c.rel_max_err = worst_err > 0.0 ? c.max_err / worst_err : 0.0;
    }
  }
  return grid;
}

// One table: a row of the paper's values, then one row per iteration count.
template <class Value, class Paper>
Table grid_table(const std::string& title, const Grid& grid, Value value, Paper paper) {
  Table t{title, {"iterations"}, {}};
  for (const Finder f : kFinders) t.header.push_back(finder_name(f));
  std::vector<std::string> p{"paper (i unstated)"};
  for (const Finder f : kFinders) p.push_back(paper(f));
  t.rows.push_back(p);
  for (int it = kMinIterations; it <= kMaxIterations; ++it) {
    std::vector<std::string> r{std::to_string(it)};
    for (const Cell& c : grid[static_cast<std::size_t>(it - kMinIterations)]) r.push_back(value(c));
    t.rows.push_back(r);
  }
  return t;
}

// Runs every finder on one workload, prints its tables; false if a finder loses roots.
bool report_workload(const Workload& w, const TimingOptions& topt, Json& out) {
  const CrossCheck cc = cross_check(w);
  std::cout << "\n## " << w.name << ": " << w.polys.size() << " polynomials with a root in [0, 1]"
            << " (of " << w.candidates << " looked at)\n"
            << "reference cross-check (LR81 in long double, tolerance 1e-15): max |diff| "
            << fmt(cc.max_diff) << ", " << cc.above_1e9 << " above 1e-9, " << cc.misses
            << " misses\n";
  const Grid grid = run_finders(w, topt);

  using C = const Cell&;
  const auto paper = [](auto field) {
    return [field](Finder f) { return field(paper_table2(f)); };
  };
  grid_table(
      "Time relative to the slowest finder at the same iteration count (ns per polynomial)", grid,
      [](C c) { return fmt(c.rel_time, 2) + " (" + fmt(c.ns) + ")"; },
      paper([](const PaperTable2& p) { return fmt(p.time, 2); }))
      .print();
  grid_table(
      "MSE of s, relative to the search interval [0, 1]", grid, [](C c) { return fmt(c.mse, 2); },
      paper([](const PaperTable2& p) { return fmt(p.mse, 2); }))
      .print();
  grid_table(
      "Max error of s relative to the worst finder at the same iteration count (absolute)", grid,
      [](C c) { return fmt(c.rel_max_err, 2) + " (" + fmt(c.max_err, 2) + ")"; },
      paper([](const PaperTable2& p) { return fmt(p.max_err, 2); }))
      .print();

  Json results = Json::array();
  bool ok = true;
  std::size_t misses = 0;
  for (std::size_t i = 0; i < kIterationCounts; ++i)
    for (std::size_t f = 0; f < std::size(kFinders); ++f) {
      const Cell& c = grid[i][f];
      misses += c.misses;
      // Benchmarks validate (STYLE B8): a finder that loses roots is an error, not a slow entry.
      if (c.misses * 100 > w.polys.size()) {
        std::cerr << "FAILED: " << finder_name(kFinders[f]) << " missed " << c.misses << " of "
                  << w.polys.size() << " roots\n";
        ok = false;
      }
      results.push(Json::object()
                       .set("finder", finder_name(kFinders[f]))
                       .set("iterations", kMinIterations + static_cast<int>(i))
                       .set("ns_per_poly", c.ns)
                       .set("time_rel", c.rel_time)
                       .set("mse", c.mse)
                       .set("max_err", c.max_err)
                       .set("max_err_rel", c.rel_max_err)
                       .set("misses", c.misses));
    }
  std::cout << "\nmisses (a root exists, none reported), all finders and iteration counts: "
            << misses << '\n';
  out.push(Json::object()
               .set("workload", w.name)
               .set("polynomials", w.polys.size())
               .set("candidates", w.candidates)
               .set("cross_check", Json::object()
                                       .set("max_diff", cc.max_diff)
                                       .set("above_1e-9", cc.above_1e9)
                                       .set("misses", cc.misses))
               .set("results", results));
  return ok;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) {
  using namespace waveiso;
  using namespace waveiso::bench;
  const BenchOptions opt = parse_options(argc, argv, "roots");
  const Volume vol = load_bench_volume(opt.data_dir);
  print_context("Table 2: first-root finders, degree 9",
                vol.name + ", isovalue " + fmt(vol.iso, 6));
  std::cout << "reference: " << kExactName << (opt.quick ? "\nmode: --quick (noisy)" : "") << '\n';

  const std::size_t count = opt.quick ? 512 : 4096;
  const TimingOptions topt = opt.quick ? TimingOptions{1, 3} : TimingOptions{2, 15};
  Rng rng(0x7007u);
  Json workloads = Json::array();
  const bool volume_ok = report_workload(volume_workload(vol, count, rng), topt, workloads);
  const bool random_ok = report_workload(random_workload(count, rng), topt, workloads);

  write_json(opt.json_path, volume_record("roots (Table 2)", vol)
                                .set("degree", kDegree)
                                .set("reference", kExactName)
                                .set("quick", opt.quick)
                                .set("workloads", workloads));
  return volume_ok && random_ok ? 0 : 1;
}
