// The CPU counterpart of cuda/table_kernels.cu: the same functions as out-of-line C++ functions,
// which machine_code.py compiles with -fstack-usage to read each one's stack frame (x86-64 has 16
// vector registers, so what does not fit in them is spilled to the stack, as the GPU spills to
// local memory). `flatten` inlines everything each one calls, as a GPU kernel does, so that one
// frame is the whole computation's. Compiled only by that script; never linked.
#include "dynamic_loops.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

namespace waveiso::bench::frames {

using Segment = CellSegment<float>;

// ---- Table 1 ----
[[gnu::noinline, gnu::flatten]] Power<9, float> table1_naive(const PowerCell<3, float>& c,
                                                             const Segment& s) {
  return compose_naive(c, s);
}
[[gnu::noinline, gnu::flatten]] Power<9, float> table1_pf(const PowerCell<3, float>& c,
                                                          const Segment& s) {
  return compose_power_form(c, s);
}
[[gnu::noinline, gnu::flatten]] ScaledBernstein<9, float>
table1_sb0(const ScaledBernsteinCell<3, float>& c, const Segment& s) {
  return compose_scaled_bernstein<0>(c, s);
}
[[gnu::noinline, gnu::flatten]] ScaledBernstein<9, float>
table1_sb1(const ScaledBernsteinCell<3, float>& c, const Segment& s) {
  return compose_scaled_bernstein<1>(c, s);
}
[[gnu::noinline, gnu::flatten]] ScaledBernstein<9, float>
table1_sb2(const ScaledBernsteinCell<3, float>& c, const Segment& s) {
  return compose_scaled_bernstein<2>(c, s);
}
[[gnu::noinline, gnu::flatten]] PowerCell<3, float>
transform_power(const BSplineCell<3, float>& c) {
  return to_power(c);
}
[[gnu::noinline, gnu::flatten]] ScaledBernsteinCell<3, float>
transform_sb(const BSplineCell<3, float>& c) {
  return to_scaled_bernstein(c);
}

// ---- Table 2 ----
template <RootFinder F>
RootResult<float> find(const Bernstein<9, float>& g, int iterations) {
  return find_first_root<F>(g, RootOptions<float>{iterations, 0.0f});
}
[[gnu::noinline, gnu::flatten]] RootResult<float> table2_lr81(const Bernstein<9, float>& g,
                                                              int it) {
  return find<RootFinder::kLR81>(g, it);
}
[[gnu::noinline, gnu::flatten]] RootResult<float> table2_mr07(const Bernstein<9, float>& g,
                                                              int it) {
  return find<RootFinder::kMR07>(g, it);
}
[[gnu::noinline, gnu::flatten]] RootResult<float> table2_rf(const Bernstein<9, float>& g, int it) {
  return find<RootFinder::kRegulaFalsi>(g, it);
}
[[gnu::noinline, gnu::flatten]] RootResult<float> table2_sturm(const Bernstein<9, float>& g,
                                                               int it) {
  return find<RootFinder::kSturm>(g, it);
}
[[gnu::noinline, gnu::flatten]] RootResult<float> table2_sturm_f32(const Bernstein<9, float>& g,
                                                                   int it) {
  return find_first_root_sturm<9, float, float>(g, RootOptions<float>{it, 0.0f});
}

// ---- §3.6 ----
[[gnu::noinline, gnu::flatten]] RootResult<float>
unroll_templated(const ScaledBernsteinCell<3, float>& c, const Segment& s, float shift, int it) {
  return templated_pipeline(c, s, shift, RootOptions<float>{it, 0.0f});
}
[[gnu::noinline, gnu::flatten]] RootResult<float>
unroll_dynamic(const dynamic::Cell<float>& c, const Segment& s, float shift, int degree, int it) {
  return dynamic::dynamic_pipeline(degree, c, s, shift, it);
}

} // namespace waveiso::bench::frames
