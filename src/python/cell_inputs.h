// The per-cell inputs shared by compose() and solve_cells(): B-spline cells and the local
// coordinates of their segments, validated and in compute precision.
#pragma once

#include <cstring>

#include "array_args.h"
#include "waveiso/poly/compose.h"

namespace waveiso::python {

// Checks shapes against `degree`, types, and that u0 and u1 are finite (cells may hold NaN:
// that is data, reported per cell by the root finders as INVALID).
void require_cell_inputs(const InputArray& cells, const InputArray& u0, const InputArray& u1,
                         int degree);

template <class T>
struct CellInputs {
  ContiguousInput<T> cells, u0, u1;
  size_t count;

  CellInputs(const InputArray& c, const InputArray& a, const InputArray& b)
      : cells(c), u0(a), u1(b), count(c.shape(0)) {}

  template <int D>
  BSplineCell<D, T> cell(size_t i) const {
    BSplineCell<D, T> r;
    std::memcpy(r.c, cells.data() + i * sizeof(r.c) / sizeof(T), sizeof(r.c)); // [x][y][z] rows
    return r;
  }

  CellSegment<T> segment(size_t i) const {
    CellSegment<T> s;
    for (int a = 0; a < 3; ++a) {
      s.u0[a] = u0.data()[3 * i + a];
      s.u1[a] = u1.data()[3 * i + a];
    }
    return s;
  }
};

} // namespace waveiso::python
