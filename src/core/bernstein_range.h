// A tight bound on the B-spline field over a box of cells: the union of the cells' Bernstein
// coefficient ranges (the field lies in the convex hull of a cell's Bernstein coefficients).
// It bounds the octree nodes of both the single-resolution octree (octree.cpp) and the
// multiresolution one (src/cpu/lod_reconstruction.cpp); the cheaper range of the B-spline
// coefficients that the cells read is D cells wider, and lets rays visit about three times as
// many cells on the shared scans (BENCHMARKS.md, Table 3's work table).
//
// The transform runs separably over the whole box, x then y then z, so neighbouring cells share
// the work of the rows they share: (b+D)²·b + (D+1)·b·(b+D)·b + ... one-dimensional transforms of
// D+1 coefficients, instead of 3·(D+1)² per cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "dispatch.h"
#include "waveiso/accel/octree.h"
#include "waveiso/poly/polynomial.h"
#include "waveiso/scene/grid.h"
#include "waveiso/spline/cell.h"

namespace waveiso {

// Cells [lo, hi] per axis (cell-space indices) of grid g, degree D.
template <int D>
MinMax bernstein_range(const CoefficientGrid& g, const int (&lo)[3], const int (&hi)[3]) {
  const int n[3] = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  const int w[3] = {n[0] + D, n[1] + D, n[2] + D}; // coefficient window per axis
  const int bx = n[0] * (D + 1), by = n[1] * (D + 1); // Bernstein coefficients per axis after a pass
  thread_local std::vector<float> a, b;
  a.resize(std::size_t(w[2]) * w[1] * bx);  // after x: [z][y][bx]
  b.resize(std::size_t(w[2]) * by * bx);    // after y: [z][by][bx]
  float c[D + 1], out[D + 1];
  for (int z = 0; z < w[2]; ++z)
    for (int y = 0; y < w[1]; ++y) {
      const float* row = g.at(lo[0] - D / 2, lo[1] - D / 2 + y, lo[2] - D / 2 + z);
      float* dst = a.data() + (std::size_t(z) * w[1] + y) * bx;
      for (int cell = 0; cell < n[0]; ++cell) {
        for (int i = 0; i <= D; ++i) c[i] = row[cell + i];
        bspline_to_bernstein_1d<D>(c, out);
        for (int i = 0; i <= D; ++i) dst[cell * (D + 1) + i] = out[i];
      }
    }
  for (int z = 0; z < w[2]; ++z)
    for (int x = 0; x < bx; ++x)
      for (int cell = 0; cell < n[1]; ++cell) {
        for (int i = 0; i <= D; ++i) c[i] = a[(std::size_t(z) * w[1] + cell + i) * bx + x];
        bspline_to_bernstein_1d<D>(c, out);
        for (int i = 0; i <= D; ++i) b[(std::size_t(z) * by + cell * (D + 1) + i) * bx + x] = out[i];
      }
  MinMax r{INFINITY, -INFINITY};
  for (int y = 0; y < by; ++y)
    for (int x = 0; x < bx; ++x)
      for (int cell = 0; cell < n[2]; ++cell) {
        for (int i = 0; i <= D; ++i) c[i] = b[(std::size_t(cell + i) * by + y) * bx + x];
        bspline_to_bernstein_1d<D>(c, out);
        for (int i = 0; i <= D; ++i) r = {std::min(r.lo, out[i]), std::max(r.hi, out[i])};
      }
  // Widened by 128 units of float rounding of its magnitude: a cell's own test
  // (render/exact_method.h) takes the range of the float transform of c − iso, not of c, whose
  // rounding differs from this one by up to some 30 units of the coefficients' magnitude, and a
  // node must hold the isovalue wherever that test would let a cell through.
  if (!(r.lo <= r.hi)) return r; // no cells
  const float slack = std::max(std::fabs(r.lo), std::fabs(r.hi)) * 0x1p-17f;
  return {r.lo - slack, r.hi + slack};
}

// The field of cell c of grid g over the part [u0, u1] of it (cell-local coordinates per axis,
// 0 <= u0 < u1 <= 1): the range of the cell's Bernstein coefficients subdivided to that box,
// which bounds the field there more tightly than the whole cell's. Per axis, the B-spline to
// Bernstein transform and the restriction are one (D+1)² matrix, applied separably; in double
// from the float coefficients, rounded outwards to float.
template <int D>
MinMax bernstein_subcell_range(const CoefficientGrid& g, const int (&c)[3], const double (&u0)[3],
                               const double (&u1)[3]) {
  double m[3][D + 1][D + 1]; // [axis][restricted Bernstein i][B-spline j]
  for (int a = 0; a < 3; ++a)
    for (int j = 0; j <= D; ++j) {
      double e[D + 1] = {};
      Bernstein<D, double> col;
      e[j] = 1.0;
      bspline_to_bernstein_1d<D, double>(e, col.c);
      col = restrict_to(col, u0[a], u1[a]);
      for (int i = 0; i <= D; ++i) m[a][i][j] = col[i];
    }
  double t[D + 1][D + 1][D + 1], u[D + 1][D + 1][D + 1]; // [z][y][x]
  for (int z = 0; z <= D; ++z)
    for (int y = 0; y <= D; ++y) {
      const float* row = g.at(c[0] - D / 2, c[1] - D / 2 + y, c[2] - D / 2 + z);
      for (int i = 0; i <= D; ++i) {
        double acc = 0;
        for (int j = 0; j <= D; ++j) acc += m[0][i][j] * row[j];
        t[z][y][i] = acc;
      }
    }
  for (int z = 0; z <= D; ++z)
    for (int i = 0; i <= D; ++i)
      for (int x = 0; x <= D; ++x) {
        double acc = 0;
        for (int j = 0; j <= D; ++j) acc += m[1][i][j] * t[z][j][x];
        u[z][i][x] = acc;
      }
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i <= D; ++i)
    for (int y = 0; y <= D; ++y)
      for (int x = 0; x <= D; ++x) {
        double acc = 0;
        for (int j = 0; j <= D; ++j) acc += m[2][i][j] * u[j][y][x];
        lo = std::min(lo, acc);
        hi = std::max(hi, acc);
      }
  float flo = float(lo), fhi = float(hi);
  if (double(flo) > lo) flo = std::nextafter(flo, -INFINITY);
  if (double(fhi) < hi) fhi = std::nextafter(fhi, INFINITY);
  return {flo, fhi};
}

inline MinMax bernstein_subcell_range(int degree, const CoefficientGrid& g, const int (&c)[3],
                                      const double (&u0)[3], const double (&u1)[3]) {
  return with_degree(degree, [&](auto d) { return bernstein_subcell_range<d.value>(g, c, u0, u1); });
}

inline MinMax bernstein_range(int degree, const CoefficientGrid& g, const int (&lo)[3], const int (&hi)[3]) {
  return with_degree(degree, [&](auto d) { return bernstein_range<d.value>(g, lo, hi); });
}

} // namespace waveiso
