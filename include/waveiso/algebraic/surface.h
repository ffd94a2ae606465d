// A single algebraic surface {f = 0} inside an axis-aligned box (paper §4.1, Figure 4), as the
// per-ray code reads it.
//
// f is a trivariate polynomial of per-axis degree <= kMaxAxisDegree, so of total degree
// d <= kMaxSurfaceDegree: along any ray it is a univariate polynomial of degree <= d. The host
// (src/core/surface.h) stores it here in *box coordinates* x_n = (x - centre) / half, which map
// the box onto [-1, 1]^3, scaled so that its largest coefficient has magnitude 1. Neither changes
// the zero set; both keep float's exponent range and relative precision where the rays are.
//
// Two forms of the same polynomial:
//   power   dense power-form coefficients a[i][j][k] in box coordinates, with masks of the
//           non-zero ones (k_mask[i][j] bit k, row_mask bit i, degree_mask bit i+j+k, and for
//           exponents up to 3 all of them in one word, term_mask bit term_bit(i, j, k)): what the
//           compositions (compose_surface.h) read, skipping what is zero.
//   terms   the non-zero monomials a · x^e0 y^e1 z^e2: for the value and gradient at a hit.
//
// Pointer-free and trivially copyable: the same struct is a CPU renderer's scene and a kernel
// argument (about 4.2 KiB, within CUDA's 32 KiB parameter space since 12.1).
#pragma once

#include <cstdint>

#include "waveiso/core/config.h"
#include "waveiso/math/vec3.h"

namespace waveiso {

inline constexpr int kMaxAxisDegree = 6;
inline constexpr int kMaxSurfaceDegree = 3 * kMaxAxisDegree;
inline constexpr int kMaxSurfaceTerms = (kMaxAxisDegree + 1) * (kMaxAxisDegree + 1) * (kMaxAxisDegree + 1);

struct SurfaceTerm {
  float a;             // coefficient, box coordinates
  std::uint8_t e[3];   // exponents of x, y, z
};

// The bit of the monomial x^i y^j z^k in SurfaceView::term_mask (exponents up to 3).
WAVEISO_HD constexpr int term_bit(int i, int j, int k) { return 16 * i + 4 * j + k; }

struct SurfaceView {
  int degree = 0;                 // total degree d of f: the degree of f along a ray
  int axis_degree[3] = {0, 0, 0}; // highest exponent per axis
  int tensor_degree = 0;          // D = the largest axis degree
  float power[kMaxAxisDegree + 1][kMaxAxisDegree + 1][kMaxAxisDegree + 1] = {};
  std::uint8_t k_mask[kMaxAxisDegree + 1][kMaxAxisDegree + 1] = {}; // bit k: power[i][j][k] != 0
  std::uint8_t row_mask = 0;                                         // bit i: some power[i][.][.] != 0
  std::uint32_t degree_mask = 0;                                     // bit m: a term of degree m
  std::uint64_t term_mask = 0; // bit term_bit(i, j, k): power[i][j][k] != 0, for exponents up to 3
  int term_count = 0;
  SurfaceTerm terms[kMaxSurfaceTerms] = {};
  Vec3<float> centre{0, 0, 0}, half{1, 1, 1}, inv_half{1, 1, 1}; // world box: centre ± half
};

// World point -> box coordinates.
WAVEISO_HD inline Vec3<float> to_box(const SurfaceView& s, Vec3<float> p) {
  return {(p.x - s.centre.x) * s.inv_half.x, (p.y - s.centre.y) * s.inv_half.y,
          (p.z - s.centre.z) * s.inv_half.z};
}

// The ray o + t·d (box coordinates) clipped to [-1, 1]^3 and to t >= t_min: [t0, t1], or false
// where it misses. A direction component of 0 (or -0) is a slab test on the origin alone.
WAVEISO_HD inline bool clip_to_unit_box(Vec3<float> o, Vec3<float> d, float t_min, float& t0, float& t1) {
  t0 = t_min;
  t1 = __builtin_huge_valf();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (!(o[a] >= -1.0f && o[a] <= 1.0f)) return false; // also false for NaN
      continue;
    }
    const float inv = 1.0f / d[a];
    float ta = (-1.0f - o[a]) * inv, tb = (1.0f - o[a]) * inv;
    if (ta > tb) {
      const float x = ta;
      ta = tb;
      tb = x;
    }
    t0 = ta > t0 ? ta : t0; // comparisons, not fmaxf/fminf (library calls on x86-64)
    t1 = tb < t1 ? tb : t1;
  }
  return t0 <= t1; // false for NaN too
}

// Value and gradient (box coordinates) of f at box point p, from the terms: per-axis powers, then
// one pass over the monomials. For normals at hits: analytic, never a difference quotient.
struct SurfaceGradient {
  float value;
  float gradient[3];
};

WAVEISO_HD inline SurfaceGradient evaluate_surface(const SurfaceView& s, Vec3<float> p) {
  float pw[3][kMaxAxisDegree + 1]; // pw[a][e] = p_a^e
  for (int a = 0; a < 3; ++a) {
    pw[a][0] = 1.0f;
    for (int e = 1; e <= s.axis_degree[a]; ++e) pw[a][e] = pw[a][e - 1] * p[a];
  }
  SurfaceGradient r{0.0f, {0.0f, 0.0f, 0.0f}};
  for (int t = 0; t < s.term_count; ++t) {
    const SurfaceTerm& m = s.terms[t];
    const int i = m.e[0], j = m.e[1], k = m.e[2];
    const float px = pw[0][i], py = pw[1][j], pz = pw[2][k];
    r.value += m.a * px * py * pz;
    if (i > 0) r.gradient[0] += m.a * float(i) * pw[0][i - 1] * py * pz;
    if (j > 0) r.gradient[1] += m.a * float(j) * px * pw[1][j - 1] * pz;
    if (k > 0) r.gradient[2] += m.a * float(k) * px * py * pw[2][k - 1];
  }
  return r;
}

} // namespace waveiso
