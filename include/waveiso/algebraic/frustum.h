// The frustum form of Reimers & Seland [RS08], per ray: the baseline of the paper's Figure 4.
//
// The view frustum is parametrised by (u, v, w) in [0, 1]^3: (u, v) a point of the image
// rectangle (pixel edges col0 .. col0+cols, row0 .. row0+rows), w the depth between the near and
// far planes z_near, z_far (distances along the camera's forward axis):
//     p(u, v, w) = eye + (z_near + w (z_far - z_near)) · (forward + ndc_x(u) right + ndc_y(v) up).
// p is affine in each of u, v, w, so f∘p has degree d in each: the frustum form is its
// tensor-product Bernstein form  f(p(u, v, w)) = sum_ijk b_ijk B_i(u) B_j(v) B_k(w), computed once
// per frame on the host (src/cpu/frustum_form.h). For the ray of pixel (r, c), (u, v) is fixed,
// and the Bernstein coefficients of its polynomial in w are
//     c_k = sum_j ( sum_i b_ijk B_i(u_c) ) B_j(v_r) = sum_j E_c[j][k] · V_r[j],
// two matrix products in which everything shared by rays is precomputed: E (one (d+1)×(d+1)
// matrix per image column, the product of the frustum form with the columns' basis values) and V
// (the rows' basis values). Per ray that leaves (d+1)^2 multiply-adds.
//
// The surface is the part of {f = 0} inside the box, as for our method: each ray is clipped to
// the box exactly as there (same function, same interval [t0, t1]), its w-polynomial restricted
// to the matching [w0, w1] by two de Casteljau splits, and then the same root finder runs on it.
// (RS08 search the whole frustum depth range; the restriction makes both methods solve the same
// problem, and costs 2 · d(d+1)/2 lerps per ray.)
#pragma once

#include "waveiso/algebraic/surface.h"
#include "waveiso/poly/polynomial.h"

namespace waveiso {

struct FrustumView {
  int degree = 0;                   // d
  int col0 = 0, row0 = 0;           // first pixel column and row the frustum covers
  int cols = 0, rows = 0;           // pixels covered (0: the box is not in view)
  const float* columns = nullptr;   // cols × (d+1) × (d+1): E_c[j][k] at ((c·(d+1)) + j)·(d+1) + k
  const float* row_basis = nullptr; // rows × (d+1): V_r[j] = B_j(v_r)
  float z_near = 0, z_far = 0;      // depth range of the frustum along the forward axis

  WAVEISO_HD bool covers(int r, int c) const {
    return c >= col0 && c < col0 + cols && r >= row0 && r < row0 + rows;
  }
};

// The Bernstein coefficients in w in [0, 1] of the ray of pixel (r, c), which covers(r, c).
// Precondition: N == fv.degree.
template <int N>
WAVEISO_HD inline Bernstein<N, float> frustum_ray_polynomial(const FrustumView& fv, int r, int c) {
  const float* E = fv.columns + std::int64_t(c - fv.col0) * (N + 1) * (N + 1);
  const float* V = fv.row_basis + std::int64_t(r - fv.row0) * (N + 1);
  Bernstein<N, float> g{};
  WAVEISO_UNROLL
  for (int k = 0; k <= N; ++k) g[k] = 0.0f;
  WAVEISO_UNROLL
  for (int j = 0; j <= N; ++j) {
    const float vj = V[j];
    WAVEISO_UNROLL
    for (int k = 0; k <= N; ++k) g[k] = g[k] + E[j * (N + 1) + k] * vj;
  }
  return g;
}

} // namespace waveiso
