// Table 1, operation counts: every method instantiated with the op-counting scalar (op_count.h).
#include "compose_bench.h"
#include "convert.h"

namespace waveiso::bench {

template <int D>
void count_ops_all(const CellSample<D>& sample, Results& res) {
  const auto to_counted = [](float x) { return Counted::input(x); };
  const auto cell = map_cell<Counted>(sample.cell, to_counted);
  const auto seg = map_segment<Counted>(sample.seg, to_counted);
  for_each_method([&]<Composition C>() {
    MethodOps& ops = res[index_of(C)].ops;
    TransformedCell<C, D, Counted> t{};
    ops.transform = count_ops([&] { t = transform_for<C>(cell); });
    decltype(compose_only<C>(t, seg)) f{};
    ops.compose = count_ops([&] { f = compose_only<C>(t, seg); });
    Bernstein<3 * D, Counted> g{};
    ops.to_bernstein = count_ops([&] { g = as_bernstein(f); });
  });
}

template void count_ops_all<1>(const CellSample<1>&, Results&);
template void count_ops_all<2>(const CellSample<2>&, Results&);
template void count_ops_all<3>(const CellSample<3>&, Results&);

} // namespace waveiso::bench
