// Which cell holds an index-space point, and that cell's B-spline coefficients (DESIGN §1).
//
// Host-side helpers of evaluate(), which reads the caller's array as it is (any of its dtypes,
// indices clamped) and computes in double. The renderer has its own lookup, on its padded
// float32 grid (scene/grid.h gather_cell, render/sampling_method.h cell_at); both follow the rule below.
//
// Per axis (cell.h): for odd D the cell of x is [i, i+1] with i = floor(x), for even D it is
// [i-1/2, i+1/2] with i = floor(x + 1/2); the cell reads coefficients i - D/2 .. i - D/2 + D,
// clamped to [0, n-1] (mode="nearest"), and its local coordinate is u = x - i (+ 1/2 for even D).
// One exception, for odd D: x = n-1 (the upper face of the box) belongs to the last cell
// [n-2, n-1], at u = 1, rather than to the cell beyond the box. The value is the same either way
// (the spline is continuous); for D = 1, whose gradient jumps at sample planes, this returns
// the one-sided gradient from inside the box instead of the zero gradient of the clamped region.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "waveiso/spline/cell.h"

namespace waveiso::python {

struct AxisCell {
  int64_t first; // index of the first coefficient (may lie outside [0, n-1]: clamped on read)
  double u;      // local coordinate in [0, 1]
};

// Precondition: 0 <= x <= n-1, n >= 1.
template <int D>
AxisCell locate_on_axis(double x, int64_t n) {
  int64_t i = 0;
  if constexpr (D % 2 == 1) {
    i = std::min(static_cast<int64_t>(std::floor(x)), std::max<int64_t>(n - 2, 0));
  } else {
    i = static_cast<int64_t>(std::floor(x + 0.5));
  }
  return {i + kFirstCoefficientOffset<D>, x - static_cast<double>(i) + kCellShift<D>};
}

// A C-contiguous volume of shape (nz, ny, nx), read with clamped indices.
template <class V>
struct VolumeView {
  const V* data;
  int64_t nx, ny, nz;

  V at_clamped(int64_t x, int64_t y, int64_t z) const {
    x = std::clamp<int64_t>(x, 0, nx - 1);
    y = std::clamp<int64_t>(y, 0, ny - 1);
    z = std::clamp<int64_t>(z, 0, nz - 1);
    return data[(z * ny + y) * nx + x];
  }
};

// The (D+1)^3 coefficients of the cell whose first coefficient is (fx, fy, fz), as c[x][y][z].
template <int D, class T, class V>
BSplineCell<D, T> gather_cell(const VolumeView<V>& volume, int64_t fx, int64_t fy, int64_t fz) {
  BSplineCell<D, T> cell{};
  for (int a = 0; a <= D; ++a)
    for (int b = 0; b <= D; ++b)
      for (int c = 0; c <= D; ++c)
        cell.c[a][b][c] = static_cast<T>(volume.at_clamped(fx + a, fy + b, fz + c));
  return cell;
}

} // namespace waveiso::python
