// Kernels whose machine code machine_code.py inspects (registers, stack, FMUL/FADD/FFMA): one per
// composition method of Table 1 (D = 3, float), per basis transform, per root finder of Table 2
// (degree 9, float), and the two variants of the §3.6 unrolling factor. Each loads its inputs from
// global memory and stores its result, as a renderer's kernel would, so nothing is optimised away.
// machine_code.py reads them from a cubin (no GPU needed); cuda_table_bench launches and times them.
#include "../dynamic_loops.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

using namespace waveiso;

namespace {
__device__ int thread_index() { return static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x); }
} // namespace

// ---- Table 1: composition alone, on a cell already in the method's basis ----------------------

extern "C" __global__ void table1_naive(const PowerCell<3, float>* cells,
                                        const CellSegment<float>* segs, Power<9, float>* out,
                                        int n) {
  const int i = thread_index();
  if (i < n) out[i] = compose_naive(cells[i], segs[i]);
}

extern "C" __global__ void table1_pf(const PowerCell<3, float>* cells,
                                     const CellSegment<float>* segs, Power<9, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = compose_power_form(cells[i], segs[i]);
}

extern "C" __global__ void table1_sb0(const ScaledBernsteinCell<3, float>* cells,
                                      const CellSegment<float>* segs,
                                      ScaledBernstein<9, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = compose_scaled_bernstein<0>(cells[i], segs[i]);
}

extern "C" __global__ void table1_sb1(const ScaledBernsteinCell<3, float>* cells,
                                      const CellSegment<float>* segs,
                                      ScaledBernstein<9, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = compose_scaled_bernstein<1>(cells[i], segs[i]);
}

extern "C" __global__ void table1_sb2(const ScaledBernsteinCell<3, float>* cells,
                                      const CellSegment<float>* segs,
                                      ScaledBernstein<9, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = compose_scaled_bernstein<2>(cells[i], segs[i]);
}

// ---- basis transforms from B-spline coefficients (counted apart from Table 1) -----------------

extern "C" __global__ void transform_power(const BSplineCell<3, float>* cells,
                                           PowerCell<3, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = to_power(cells[i]);
}

extern "C" __global__ void transform_sb(const BSplineCell<3, float>* cells,
                                        ScaledBernsteinCell<3, float>* out, int n) {
  const int i = thread_index();
  if (i < n) out[i] = to_scaled_bernstein(cells[i]);
}

// ---- Table 2: root finders, degree 9, iteration count at run time ------------------------------

template <RootFinder F>
__device__ void find_roots(const Bernstein<9, float>* polys, RootResult<float>* out, int iterations,
                           int n) {
  const int i = thread_index();
  if (i < n) out[i] = find_first_root<F>(polys[i], RootOptions<float>{iterations, 0.0f});
}

extern "C" __global__ void table2_lr81(const Bernstein<9, float>* p, RootResult<float>* out, int it,
                                       int n) {
  find_roots<RootFinder::kLR81>(p, out, it, n);
}
extern "C" __global__ void table2_mr07(const Bernstein<9, float>* p, RootResult<float>* out, int it,
                                       int n) {
  find_roots<RootFinder::kMR07>(p, out, it, n);
}
extern "C" __global__ void table2_rf(const Bernstein<9, float>* p, RootResult<float>* out, int it,
                                     int n) {
  find_roots<RootFinder::kRegulaFalsi>(p, out, it, n);
}
extern "C" __global__ void table2_sturm(const Bernstein<9, float>* p, RootResult<float>* out,
                                        int it, int n) {
  find_roots<RootFinder::kSturm>(p, out, it, n);
}

// Sturm with its sequence in float, as the paper ran it (the core's default accumulates in double).
extern "C" __global__ void table2_sturm_f32(const Bernstein<9, float>* p, RootResult<float>* out,
                                            int it, int n) {
  const int i = thread_index();
  if (i < n) out[i] = find_first_root_sturm<9, float, float>(p[i], RootOptions<float>{it, 0.0f});
}

// ---- §3.6: SB2 + LR81, templated and with the degree at run time --------------------------------

extern "C" __global__ void unroll_templated(const ScaledBernsteinCell<3, float>* cells,
                                            const CellSegment<float>* segs, float shift,
                                            int iterations, RootResult<float>* out, int n) {
  const int i = thread_index();
  if (i < n)
    out[i] =
        bench::templated_pipeline(cells[i], segs[i], shift, RootOptions<float>{iterations, 0.0f});
}

extern "C" __global__ void unroll_dynamic(const bench::dynamic::Cell<float>* cells,
                                          const CellSegment<float>* segs, float shift, int degree,
                                          int iterations, RootResult<float>* out, int n) {
  const int i = thread_index();
  if (i < n)
    out[i] = bench::dynamic::dynamic_pipeline(degree, cells[i], segs[i], shift, iterations);
}
