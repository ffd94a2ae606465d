// Would rays in SIMD packets pay? (issue 3: "rays in SIMD packets where it pays (measure it)")
//
// The core is generic in its scalar type, so the same basis transform + SB2 composition runs on a
// vector type whose lanes are eight different cells (eight rays of a packet, each in its own
// cell). This measures the best case of packets: all lanes busy with the same step, no
// traversal, no divergence. Reported per cell against the scalar code on the same cells; the
// render's split (render_bench) says how much of a frame that part is.
//
//   simd_bench [--quick] [--data DIR] [--json PATH]
#include <cstring>
#include <iostream>
#include <vector>

#include "cell_samples.h"
#include "cli.h"
#include "report.h"
#include "timing.h"
#include "waveiso/poly/compose.h"

namespace waveiso::bench {
namespace {

constexpr int kLanes = 8;

// Eight floats as one value: GCC's vector extension (lowered to SSE pairs, or one AVX register
// with -mavx). Just what the composition templates need: + - * /, and construction from numbers.
struct Lanes {
  typedef float Raw __attribute__((vector_size(4 * kLanes)));
  Raw v;
  Lanes() = default;
  Lanes(Raw r) : v(r) {}
  explicit Lanes(float x) : v(Raw{} + x) {}
  explicit Lanes(int x) : Lanes(float(x)) {}
  explicit Lanes(double x) : Lanes(float(x)) {}
};
inline Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
inline Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
inline Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
inline Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
inline Lanes operator-(Lanes a) { return Lanes(-a.v); }

using Samples = std::vector<CellSample<3>>;

// transform + SB2 + unscale, one cell at a time
WAVEISO_BENCH_KERNEL void scalar_pass(const Samples& s, std::vector<Bernstein<9, float>>& out) {
  for (std::size_t i = 0; i < s.size(); ++i)
    out[i] = unscale(compose_scaled_bernstein<2>(to_scaled_bernstein(s[i].cell), s[i].seg));
}

// the same, eight cells per call, lanes transposed in and out
WAVEISO_BENCH_KERNEL void simd_pass(const Samples& s, std::vector<Bernstein<9, float>>& out) {
  for (std::size_t base = 0; base + kLanes <= s.size(); base += kLanes) {
    BSplineCell<3, Lanes> cell;
    CellSegment<Lanes> seg;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          for (int l = 0; l < kLanes; ++l) cell.c[i][j][k].v[l] = s[base + l].cell.c[i][j][k];
    for (int a = 0; a < 3; ++a)
      for (int l = 0; l < kLanes; ++l) {
        seg.u0[a].v[l] = s[base + l].seg.u0[a];
        seg.u1[a].v[l] = s[base + l].seg.u1[a];
      }
    const Bernstein<9, Lanes> g = unscale(compose_scaled_bernstein<2>(to_scaled_bernstein(cell), seg));
    for (int m = 0; m <= 9; ++m)
      for (int l = 0; l < kLanes; ++l) out[base + l][m] = g[m].v[l];
  }
}

int run(int argc, char** argv) {
  const BenchOptions opt = parse_options(argc, argv, "simd");
  const Volume v = load_bench_volume(opt.data_dir);
  print_context("SIMD packets: transform + SB2 composition, 8 cells per vector vs 1", v.name);
  Rng rng(20261213);
  const Samples samples = active_samples<3>(v, opt.quick ? 1024 : 8192, rng);
  std::vector<Bernstein<9, float>> a(samples.size()), b(samples.size());
  TimingOptions t;
  if (opt.quick) t.repetitions = 3;
  const std::vector<double> ns = median_pass_ns({[&] { scalar_pass(samples, a); }, [&] { simd_pass(samples, b); }}, t);
  double worst = 0; // the lanes must compute exactly what the scalar code does
  for (std::size_t i = 0; i < samples.size(); ++i)
    for (int m = 0; m <= 9; ++m) worst = std::max(worst, double(std::abs(a[i][m] - b[i][m])) / (1.0 + std::abs(a[i][m])));
  const double per_scalar = ns[0] / double(samples.size()), per_simd = ns[1] / double(samples.size());
  Table table{"Basis transform + SB2 composition, tri-cubic, per cell (" + std::to_string(samples.size()) + " active cells)",
              {"variant", "ns per cell", "speed-up"}, {}};
  table.rows.push_back({"scalar float", fmt(per_scalar, 3), "1"});
  table.rows.push_back({"8 lanes (GCC vector extension)", fmt(per_simd, 3), fmt(per_scalar / per_simd, 3)});
  table.print();
  std::cout << "\nmax relative difference between lanes and scalar: " << fmt(worst, 3) << '\n';
  write_json(opt.json_path, Json::object().set("machine", machine_json()).set("scalar_ns_per_cell", per_scalar)
                                .set("simd8_ns_per_cell", per_simd).set("speedup", per_scalar / per_simd).set("max_rel_diff", worst));
  if (worst > 1e-5) {
    std::cerr << "simd_bench: lanes disagree with the scalar code\n";
    return 1;
  }
  return 0;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::run(argc, argv); }
