// The parts of the Table 1 benchmark (compose_bench.cpp), one translation unit each, so that only
// the timed part is compiled with the benchmark flags and the two cores build them side by side:
//   compose_ops.cpp       op counts with the op-counting scalar          (-O1: not timed)
//   compose_accuracy.cpp  float32 errors against the exact reference     (-O1: not timed)
//   compose_timing.cpp    time per cell                                  (the benchmark flags)
// Each defines its function and instantiates it for D = 1, 2, 3.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <vector>

#include "cell_samples.h"
#include "compose_methods.h"
#include "op_count.h"
#include "reference.h"
#include "rng.h"
#include "timing.h"

namespace waveiso::bench {

struct MethodOps {
  OpTally transform;    // B-spline coefficients -> the method's basis
  OpTally compose;      // the composition alone: Table 1
  OpTally to_bernstein; // the result -> standard Bernstein form (root finders' input)
};

// Squared coefficient errors of Bernstein coefficients, each divided by the reference's largest
// coefficient magnitude.
struct ErrorStats {
  double sum_sq = 0.0;
  double max_abs = 0.0;
  long long count = 0;

  template <int N>
  void add(const Bernstein<N, Exact>& approx, const Bernstein<N, Exact>& ref) {
    double scale = 0.0;
    for (int m = 0; m <= N; ++m) scale = std::max(scale, std::abs(to_double(ref[m])));
    if (!(scale > 0.0)) return; // the zero polynomial has no relative error
    for (int m = 0; m <= N; ++m) {
      const double e = to_double(Exact(approx[m] - ref[m])) / scale;
      sum_sq += e * e;
      max_abs = std::max(max_abs, std::abs(e));
      ++count;
    }
  }
  // In units of 1e-12, the paper's scale.
  double mse_e12() const { return count ? sum_sq / static_cast<double>(count) * 1e12 : 0.0; }
};

// Times per cell, relative ones to the slowest method of the degree. Errors of the composition
// alone on random polynomial data and on volume cells, and of the full float path (transform,
// compose, to Bernstein) on volume cells.
struct MethodResult {
  MethodOps ops;
  double ns_compose = 0.0, ns_full = 0.0;
  double rel_compose = 0.0, rel_full = 0.0;
  ErrorStats err_random, err_volume, err_pipeline;
};

using Results = std::array<MethodResult, std::size(kMethods)>; // indexed by Composition

constexpr std::size_t index_of(Composition c) { return static_cast<std::size_t>(c); }
static_assert(index_of(kMethods[4]) == 4, "Results are indexed in Table 1's order");

// Fills ops (the counts do not depend on the data: composition has no branches).
template <int D>
void count_ops_all(const CellSample<D>& sample, Results& res);

// Fills ns_* and rel_*; every pass runs over the whole pool.
template <int D>
void time_all(const std::vector<CellSample<D>>& pool, float iso, const TimingOptions& topt,
              Results& res);

// Fills err_*: err_volume and err_pipeline on the first `cases` cells of the pool, err_random on
// as many random polynomials. Returns false if the exact reference fails its self-check.
template <int D>
bool measure_errors(const std::vector<CellSample<D>>& pool, std::size_t cases, Rng& rng,
                    Results& res);

} // namespace waveiso::bench
