// The per-tile work of the surface renderer, templated on everything chosen at run time (method,
// composition, degree, root finder) so that the hot loop has no branch on them. The selection
// tables are instantiated in surface_{homogeneous,tensor,frustum}.cpp (one translation unit
// each keeps builds parallel).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

#include "flush_denormals.h"
#include "pixel.h"
#include "screen_bounds.h"
#include "surface_render.h"
#include "waveiso/algebraic/trace_surface.h"

namespace waveiso::cpu {

inline constexpr int kSurfaceTile = 16; // pixels per tile side

struct SurfaceTileJob {
  const SurfaceView* surface;
  const CameraFrame* camera;
  const ScreenBounds* bounds; // pixels outside cannot see the box: misses, not traced
  const FrustumView* frustum; // method kFrustum only
  Vec3<float> eye_box;        // the eye in box coordinates
  RootOptions<float> roots;
  const Material* material;
  Frame* frame;
  int tiles_x;
};

struct TileCounts {
  std::int64_t hits = 0, box_rays = 0, iterations = 0;
};

using SurfaceTileFn = TileCounts (*)(const SurfaceTileJob&, int tile);

// Every pixel of the tile: its ray (DESIGN §1), trace(r, c, direction in box coordinates, length
// of the unnormalised frustum direction), and the pixel written from the hit; a miss outside the
// screen bounds. Denormals are flushed while the tile runs (flush_denormals.h), for every method.
template <class Trace>
TileCounts surface_tile(const SurfaceTileJob& job, int tile, const Trace& trace) {
  const FlushDenormals flush;
  const CameraFrame& cam = *job.camera;
  const SurfaceView& s = *job.surface;
  const ScreenBounds& b = *job.bounds;
  const int tx = tile % job.tiles_x, ty = tile / job.tiles_x;
  TileCounts counts;
  for (int r = ty * kSurfaceTile; r < std::min((ty + 1) * kSurfaceTile, cam.height); ++r) {
    const double ndc_y = (1.0 - (r + 0.5) / cam.height * 2.0) * cam.scale_y;
    for (int c = tx * kSurfaceTile; c < std::min((tx + 1) * kSurfaceTile, cam.width); ++c) {
      if (r < b.row0 || r >= b.row0 + b.rows || c < b.col0 || c >= b.col0 + b.cols) {
        store_pixel(*job.frame, std::int64_t(r) * cam.width + c, false, 0.0f, {0, 0, 0}, {}, *job.material);
        continue;
      }
      const double ndc_x = ((c + 0.5) / cam.width * 2.0 - 1.0) * cam.scale_x;
      const Vec3<double> frustum_dir = cam.forward + ndc_x * cam.right + ndc_y * cam.up;
      const Vec3<double> dw = normalize(frustum_dir); // = CameraFrame::direction(r, c)
      const Vec3<float> db{float(dw.x * s.inv_half.x), float(dw.y * s.inv_half.y), float(dw.z * s.inv_half.z)};
      const SurfaceHit h = trace(r, c, db, length(frustum_dir));
      store_pixel(*job.frame, std::int64_t(r) * cam.width + c, h.hit, h.t,
                  {h.gradient[0], h.gradient[1], h.gradient[2]}, dw, *job.material);
      counts.hits += h.hit ? 1 : 0;
      counts.box_rays += h.in_box ? 1 : 0;
      counts.iterations += h.iterations;
    }
  }
  return counts;
}

// Kernels: K::tile<n, F> for the degree parameter n each method is dispatched on.
template <int D>
struct HomogeneousKernel { // n = d, the total degree, for tensor degree D (0: run-time D > 3)
  template <int N, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    const SurfaceExactMethod<SurfaceComposition::kHomogeneous, N, D, F> m{job.roots};
    return surface_tile(job, t, [&](int, int, Vec3<float> db, double) {
      return m.trace(*job.surface, job.eye_box, db);
    });
  }
};

struct TensorKernel { // n = D, the tensor degree; the ray polynomial has degree 3D
  template <int D, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    const SurfaceExactMethod<SurfaceComposition::kTensor, 3 * D, D, F> m{job.roots};
    return surface_tile(job, t, [&](int, int, Vec3<float> db, double) {
      return m.trace(*job.surface, job.eye_box, db);
    });
  }
};

struct FrustumKernel { // n = d
  template <int N, RootFinder F>
  static TileCounts tile(const SurfaceTileJob& job, int t) {
    const SurfaceFrustumMethod<N, F> m{job.roots};
    return surface_tile(job, t, [&](int r, int c, Vec3<float> db, double ray_length) {
      return m.trace(*job.surface, *job.frustum, r, c, job.eye_box, db, float(ray_length));
    });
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
