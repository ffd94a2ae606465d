// The per-tile work of the surface renderer, templated on everything chosen at run time (method,
// composition, degree, root finder) so that the hot loop has no branch on them. The selection
// tables are instantiated in surface_{homogeneous,homogeneous_dynamic,tensor,frustum}.cpp (one
// translation unit each keeps builds parallel).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

#include "flush_denormals.h"
#include "pixel.h"
#include "surface_render.h"
#include "waveiso/algebraic/surface_pixel.h"

namespace waveiso::cpu {

inline constexpr int kSurfaceTile = 16; // pixels per tile side

struct SurfaceTileJob {
  const SurfaceView* surface;
  const SurfaceRays* rays; // camera, screen bounds, the frustum form's tables, the eye in box coordinates
  RootOptions<float> roots;
  const Material* material;
  Frame* frame;
  int tiles_x;
};

struct TileCounts {
  std::int64_t hits = 0, box_rays = 0, iterations = 0;
};

using SurfaceTileFn = TileCounts (*)(const SurfaceTileJob&, int tile);

// Every pixel of the tile by the shared per-pixel code (surface_pixel.h: the CUDA kernel's
// threads run the same). Denormals are flushed while the tile runs (flush_denormals.h), for every
// method.
template <class Method>
TileCounts surface_tile(const SurfaceTileJob& job, int tile, const Method& method) {
  const FlushDenormals flush;
  const int width = job.rays->camera.width, height = job.rays->camera.height;
  const int tx = tile % job.tiles_x, ty = tile / job.tiles_x;
  TileCounts counts;
  const int c0 = tx * kSurfaceTile, c1 = std::min(c0 + kSurfaceTile, width);
  const int r0 = ty * kSurfaceTile, r1 = std::min(r0 + kSurfaceTile, height);
  double ndc_x[kSurfaceTile]; // each column's and row's image-plane coordinate once: a division each
  for (int c = c0; c < c1; ++c) ndc_x[c - c0] = job.rays->camera.ndc_x(c);
  for (int r = r0; r < r1; ++r) {
    const double ndc_y = job.rays->camera.ndc_y(r);
    for (int c = c0; c < c1; ++c) {
      const SurfacePixel p =
          surface_pixel(method, *job.surface, *job.rays, *job.material, r, c, ndc_x[c - c0], ndc_y);
      store_pixel(*job.frame, std::int64_t(r) * width + c, p);
      counts.hits += p.hit ? 1 : 0;
      counts.box_rays += p.in_box ? 1 : 0;
      counts.iterations += p.iterations;
    }
  }
  return counts;
}

// Kernels: K::tile<n, F> for the degree parameter n each method is dispatched on.
template <int D>
struct HomogeneousKernel { // n = d, the total degree, for tensor degree D (0: run-time D > 3)
  template <int N, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    return surface_tile(job, t, SurfaceExactMethod<SurfaceComposition::kHomogeneous, N, D, F>{job.roots});
  }
};

struct TensorKernel { // n = D, the tensor degree; the ray polynomial has degree 3D
  template <int D, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    return surface_tile(job, t, SurfaceExactMethod<SurfaceComposition::kTensor, 3 * D, D, F>{job.roots});
  }
};

struct FrustumKernel { // n = d
  template <int N, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    return surface_tile(job, t, SurfaceFrustumMethod<N, F>{job.roots});
  }
};

template <class K, int N>
constexpr std::array<SurfaceTileFn, 4> finder_row() { // in RootFinder order
  return {&K::template tile<N, RootFinder::kLR81>, &K::template tile<N, RootFinder::kMR07>,
          &K::template tile<N, RootFinder::kRegulaFalsi>, &K::template tile<N, RootFinder::kSturm>};
}

// The tile function of degree parameter n in [First, First + sizeof...(Is)) and finder f.
template <class K, int First, int... Is>
SurfaceTileFn select_tile(int n, RootFinder f, std::integer_sequence<int, Is...>) {
  static constexpr std::array<std::array<SurfaceTileFn, 4>, sizeof...(Is)> table{finder_row<K, First + Is>()...};
  return table[n - First][static_cast<int>(f)];
}

// The tile function of composition kHomogeneous for total degree `degree` and tensor degree
// D = `tensor_degree`: unrolled for D <= kMaxUnrolledDegree (D <= degree <= 3D), with run-time
// loop bounds beyond (surface_homogeneous.cpp, surface_homogeneous_dynamic.cpp).
SurfaceTileFn select_homogeneous_tile(int degree, int tensor_degree, RootFinder f);
SurfaceTileFn select_homogeneous_dynamic_tile(int degree, RootFinder f); // degree > kMaxUnrolledDegree
SurfaceTileFn select_tensor_tile(int tensor_degree, RootFinder f); // 1 <= tensor_degree <= kMaxAxisDegree
SurfaceTileFn select_frustum_tile(int degree, RootFinder f);       // 1 <= degree <= kMaxSurfaceDegree

} // namespace waveiso::cpu
