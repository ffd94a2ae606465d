// The coefficient grid: the B-spline coefficients of a volume (DESIGN §1: the samples
// themselves), stored as float32 with kGridPad layers of edge copies on every side.
//
// The padding *is* the clamp convention (mode="nearest"), applied once at build time, so the hot
// loop gathers a cell's (D+1)^3 coefficients without a single clamp or branch. Pointer-free view:
// the same struct is used on the host and, uploaded, on the device.
//
// Cell space. For odd D the cells are [i, i+1] between samples; for even D they are
// [i-1/2, i+1/2] (DESIGN §1). Rendering works in *cell space* y = x + kCellShift<D>, where every
// cell is the unit cube [c, c+1]^3 and cell c needs coefficients c - D/2 ... c - D/2 + D. The
// volume's box [0, n-1] becomes [shift, n-1+shift].
#pragma once

#include <cstdint>

#include "waveiso/core/config.h"
#include "waveiso/spline/cell.h"

namespace waveiso {

inline constexpr int kGridPad = 1; // a cell of degree <= 3 reaches at most one sample outside

struct CoefficientGrid {
  const float* data = nullptr; // padded, x fastest: (n[2]+2p) × (n[1]+2p) × (n[0]+2p)
  int n[3] = {0, 0, 0};        // samples per axis (x, y, z), unpadded
  std::int64_t stride_y = 0, stride_z = 0;

  // Coefficient (i, j, k) in sample indices; valid for -kGridPad <= i < n + kGridPad.
  WAVEISO_HD const float* at(int i, int j, int k) const {
    return data + (k + kGridPad) * stride_z + (j + kGridPad) * stride_y + (i + kGridPad);
  }
};

// Number of cells along an axis of n samples, in cell space: odd degrees have cells between
// samples, even ones centred on them.
WAVEISO_HD constexpr int cell_count(int degree, int n) { return (degree % 2 == 1) ? n - 1 : n; }
template <int D>
WAVEISO_HD constexpr int cell_count(int n) {
  return cell_count(D, n);
}

// The (D+1)^3 B-spline coefficients of cell (ci, cj, ck) (cell-space indices, each in
// [0, cell_count)), minus `offset`, as a BSplineCell c[x][y][z].
//
// Renderers pass the isovalue as the offset: since the B-spline basis is a partition of unity,
// the shifted coefficients define f - iso exactly, and a coefficient equal to the isovalue becomes
// an exact 0. Subtracting after the composition instead would leave rounding noise where the
// field equals the isovalue (a constant region then draws a surface a cell deep inside), and
// loses digits whenever |iso| is much larger than the local variation.
template <int D, class T>
WAVEISO_HD WAVEISO_INLINE BSplineCell<D, T> gather_cell(const CoefficientGrid& g, int ci, int cj, int ck,
                                                T offset = T(0)) {
  BSplineCell<D, T> cell;
  const float* base = g.at(ci - D / 2, cj - D / 2, ck - D / 2);
  WAVEISO_UNROLL
  for (int k = 0; k <= D; ++k) {
    WAVEISO_UNROLL
    for (int j = 0; j <= D; ++j) {
      const float* row = base + k * g.stride_z + j * g.stride_y;
      WAVEISO_UNROLL
      for (int i = 0; i <= D; ++i) cell.c[i][j][k] = T(row[i]) - offset;
    }
  }
  return cell;
}

} // namespace waveiso
