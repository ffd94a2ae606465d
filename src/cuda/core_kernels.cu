// Device instantiation of the shared headers, so that nvcc checks them on every build:
//   solve_cells  the algebraic core, one cell per thread, per (degree, composition, root finder);
//   trace_pixels the renderer's per-ray code (camera, octree walk, cell stepping, first hit), one
//                pixel per thread: the body of the future CUDA render kernel (issue 5), without
//                its upload and launch code.
// ptxas reports registers and stack for each (-Xptxas=-warn-spills fails on spills).
#include "waveiso/poly/compose.h"
#include "waveiso/render/camera.h"
#include "waveiso/render/trace.h"
#include "waveiso/roots/first_root.h"

namespace waveiso::cuda {

template <int D, Composition C, RootFinder F>
__global__ void solve_cells(const BSplineCell<D, float>* cells, const CellSegment<float>* segs,
                            float iso, RootOptions<float> opt, RootResult<float>* out, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  out[i] = find_first_root<F>(compose_bernstein<C>(cells[i], segs[i], iso), opt);
}

// First-hit depth per pixel; `eye` and the ray directions in cell space of degree D.
template <int D, Composition C, RootFinder F>
__global__ void trace_pixels(SceneView scene, CameraFrame cam, Vec3<float> eye, Vec3<double> inv_spacing,
                             float iso, RootOptions<float> opt, float* depth) {
  const int c = blockIdx.x * blockDim.x + threadIdx.x, r = blockIdx.y * blockDim.y + threadIdx.y;
  if (c >= cam.width || r >= cam.height) return;
  const Vec3<double> dw = cam.direction(r, c);
  const Vec3<float> d{float(dw.x * inv_spacing.x), float(dw.y * inv_spacing.y), float(dw.z * inv_spacing.z)};
  const RayHit h = trace_first_hit(scene, eye, d, 0.0f, __builtin_huge_valf(), iso, ExactMethod<D, C, F>{opt});
  depth[r * cam.width + c] = h.hit ? h.t : __builtin_huge_valf();
}

template <int D, Composition C>
void instantiate_finders() {
  (void)&solve_cells<D, C, RootFinder::kLR81>;
  (void)&solve_cells<D, C, RootFinder::kMR07>;
  (void)&solve_cells<D, C, RootFinder::kRegulaFalsi>;
  (void)&solve_cells<D, C, RootFinder::kSturm>;
  (void)&trace_pixels<D, C, RootFinder::kLR81>;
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
