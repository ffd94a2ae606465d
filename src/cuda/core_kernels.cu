// Device instantiation of the algebraic core: one kernel per (degree, composition, root finder),
// each solving one cell per thread. It is what the render kernel will do per cell, minus the
// traversal; ptxas reports registers and spills for each (-Xptxas=-warn-spills fails on spills).
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

namespace waveiso::cuda {

template <int D, Composition C, RootFinder F>
__global__ void solve_cells(const BSplineCell<D, float>* cells, const CellSegment<float>* segs,
                            float iso, RootOptions<float> opt, RootResult<float>* out, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  out[i] = find_first_root<F>(compose_bernstein<C>(cells[i], segs[i], iso), opt);
}

template <int D, Composition C>
void instantiate_finders() {
  (void)&solve_cells<D, C, RootFinder::kLR81>;
  (void)&solve_cells<D, C, RootFinder::kMR07>;
  (void)&solve_cells<D, C, RootFinder::kRegulaFalsi>;
  (void)&solve_cells<D, C, RootFinder::kSturm>;
}

template <int D>
void instantiate_compositions() {
  instantiate_finders<D, Composition::kNaive>();
  instantiate_finders<D, Composition::kPF>();
  instantiate_finders<D, Composition::kSB0>();
  instantiate_finders<D, Composition::kSB1>();
  instantiate_finders<D, Composition::kSB2>();
}

// Referenced so that every kernel is emitted.
void instantiate_all() {
  instantiate_compositions<1>();
  instantiate_compositions<2>();
  instantiate_compositions<3>();
}

} // namespace waveiso::cuda
