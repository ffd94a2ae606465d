// A ray's first hit (RayHit) and how a trace records it: a cell method sets its t and cell
// (set_hit); once the traversal ends, finish_hit evaluates the field's gradient there, for the
// normal.
#pragma once

#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/render/scene_view.h"
#include "waveiso/scene/grid.h"
#include "waveiso/spline/cell.h"

namespace waveiso {

struct RayHit {
  bool hit = false;
  float t = 0.0f;               // ray parameter of the hit
  float gradient[3] = {0, 0, 0}; // analytic gradient of the field there, index-space units
  int cell[3] = {0, 0, 0};       // the cell (cell space) that holds the hit
  int level = 0;                 // wavelet level whose cells were hit (0: full resolution)
};

namespace detail {

// A cell method reports a hit's t and cell; its gradient is evaluated once per ray, after the
// traversal, from the cell's coefficients gathered anew. Keeping the (D+1)^3 coefficients live
// through composition and root finding instead would hold that many more registers in the
// CUDA kernel's hottest loop.
//
// The gradient of f at local coordinates u of cell c: evaluate_with_gradient of the gathered cell.
// Compiled for the host by GCC or Clang, degrees 2 and 3 take a vector form: the same operations
// in the same order, for the D + 1 values of i at once in the lanes of a 4-wide vector, whose
// rows the grid holds contiguously (x is its fastest axis). Bitwise the scalar form
// (tests/cpp/test_hit_gradient.cpp); Bucky frames took 3 % (tri-cubic) and 2 % (tri-quadratic)
// less time, single-threaded. nvcc compiles the scalar form, one thread per ray.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define WAVEISO_HIT_GRADIENT_LANES 1
typedef float HitLanes __attribute__((vector_size(16)));
#endif

template <int D>
WAVEISO_HD inline void hit_gradient(const CoefficientGrid& g, const int (&c)[3], float iso,
                                    const float (&u)[3], float (&gradient)[3]) {
#ifdef WAVEISO_HIT_GRADIENT_LANES
  if constexpr (D >= 2) {
    float wu[D + 1], du[D + 1], wv[D + 1], dv[D + 1], ww[D + 1], dw[D + 1];
    bspline_weights_and_derivatives<D>(u[0], wu, du);
    bspline_weights_and_derivatives<D>(u[1], wv, dv);
    bspline_weights_and_derivatives<D>(u[2], ww, dw);
    const float* base = g.at(c[0] - D / 2, c[1] - D / 2, c[2] - D / 2);
    const HitLanes zero = {0, 0, 0, 0};
    HitLanes s = zero, s_v = zero, s_w = zero; // per i: along j, value, d/dv, d/dw
    for (int j = 0; j <= D; ++j) {
      HitLanes z = zero, z_w = zero; // per i: along k, value, d/dw
      for (int k = 0; k <= D; ++k) {
        const float* row = base + k * g.stride_z + j * g.stride_y;
        HitLanes cell_ijk;
        if constexpr (D == 3) __builtin_memcpy(&cell_ijk, row, sizeof cell_ijk);
        else cell_ijk = HitLanes{row[0], row[1], row[2], 0.0f};
        cell_ijk = cell_ijk - iso; // gather_cell's shift
        z = z + cell_ijk * ww[k];
        z_w = z_w + cell_ijk * dw[k];
      }
      s = s + z * wv[j];
      s_v = s_v + z * dv[j];
      s_w = s_w + z_w * wv[j];
    }
    float r[3] = {0.0f, 0.0f, 0.0f};
    for (int i = 0; i <= D; ++i) {
      r[0] = r[0] + s[i] * du[i];
      r[1] = r[1] + s_v[i] * wu[i];
      r[2] = r[2] + s_w[i] * wu[i];
    }
    for (int a = 0; a < 3; ++a) gradient[a] = r[a];
    return;
  }
#endif
  const BSplineCell<D, float> cell = gather_cell<D, float>(g, c[0], c[1], c[2], iso);
  const auto vg = evaluate_with_gradient(cell, u[0], u[1], u[2]);
  for (int a = 0; a < 3; ++a) gradient[a] = vg.gradient[a];
}

template <int D>
WAVEISO_HD inline void finish_hit(const SceneView& s, Vec3<float> o, Vec3<float> d, float iso,
                                  RayHit& h) {
  const Vec3<float> y = o + h.t * d;
  float u[3];
  for (int a = 0; a < 3; ++a) u[a] = min_value(max_value(y[a] - float(h.cell[a]), 0.0f), 1.0f);
  hit_gradient<D>(s.grid, h.cell, iso, u, h.gradient);
}

WAVEISO_HD inline void set_hit(RayHit& h, float t, const int (&c)[3]) {
  h.hit = true;
  h.t = t;
  for (int a = 0; a < 3; ++a) h.cell[a] = c[a];
}

} // namespace detail

} // namespace waveiso
