// Table 1, time per cell: float, on active cells of a real volume with random segments.
#include <functional>
#include <memory>

#include "compose_bench.h"

namespace waveiso::bench {
namespace {

template <Composition C, class Cell, class Out>
WAVEISO_BENCH_KERNEL void compose_kernel(const Cell* cells, const CellSegment<float>* segs,
                                         Out* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = compose_only<C>(cells[i], segs[i]);
}

// What a renderer runs per cell: transform, compose, to Bernstein, minus the isovalue.
template <Composition C, int D>
WAVEISO_BENCH_KERNEL void full_kernel(const CellSample<D>* pool, float iso,
                                      Bernstein<3 * D, float>* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = compose_bernstein<C>(pool[i].cell, pool[i].seg, iso);
}

} // namespace

template <int D>
void time_all(const std::vector<CellSample<D>>& pool, float iso, const TimingOptions& topt,
              Results& res) {
  const std::size_t n = pool.size();
  auto segs = std::make_shared<std::vector<CellSegment<float>>>(n);
  for (std::size_t i = 0; i < n; ++i) (*segs)[i] = pool[i].seg;
  auto g = std::make_shared<std::vector<Bernstein<3 * D, float>>>(n);
  std::vector<std::function<void()>> passes; // per method: composition alone, then full path
  for_each_method([&]<Composition C>() {
    auto cells = std::make_shared<std::vector<TransformedCell<C, D, float>>>(n);
    for (std::size_t i = 0; i < n; ++i) (*cells)[i] = transform_for<C>(pool[i].cell);
    auto out = std::make_shared<std::vector<decltype(compose_only<C>((*cells)[0], (*segs)[0]))>>(n);
    passes.push_back([cells, segs, out, n] {
      compose_kernel<C>(cells->data(), segs->data(), out->data(), n);
      do_not_optimize(out->data());
    });
    passes.push_back([&pool, iso, g, n] {
      full_kernel<C, D>(pool.data(), iso, g->data(), n);
      do_not_optimize(g->data());
    });
  });
  const std::vector<double> ns = median_pass_ns(passes, topt);
  double worst_compose = 0.0, worst_full = 0.0;
  for (const Composition c : kMethods) {
    MethodResult& r = res[index_of(c)];
    r.ns_compose = ns[2 * index_of(c)] / static_cast<double>(n);
    r.ns_full = ns[2 * index_of(c) + 1] / static_cast<double>(n);
    worst_compose = std::max(worst_compose, r.ns_compose);
    worst_full = std::max(worst_full, r.ns_full);
  }
  for (MethodResult& r : res) {
    r.rel_compose = r.ns_compose / worst_compose;
    r.rel_full = r.ns_full / worst_full;
  }
}

template void time_all<1>(const std::vector<CellSample<1>>&, float, const TimingOptions&, Results&);
template void time_all<2>(const std::vector<CellSample<2>>&, float, const TimingOptions&, Results&);
template void time_all<3>(const std::vector<CellSample<3>>&, float, const TimingOptions&, Results&);

} // namespace waveiso::bench
