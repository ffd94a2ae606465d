#include "cell_inputs.h"

#include "errors.h"
#include "names.h"

namespace waveiso::python {

void require_cell_inputs(const InputArray& cells, const InputArray& u0, const InputArray& u1,
                         int degree) {
  require_degree(degree);
  const int64_t k = degree + 1;
  require_shape(cells, "cells", {kAnyExtent, k, k, k},
                concat("(B-spline coefficients [x][y][z]) for degree ", degree));
  float_type_of(cells, "cells");
  const size_t n = cells.shape(0);
  for (const auto& [array, name] : {std::pair{&u0, "u0"}, std::pair{&u1, "u1"}}) {
    require_shape(*array, name, {static_cast<int64_t>(n), 3},
                  concat("(local (x, y, z) per cell, one row for each of the ", n, " cells)"));
    float_type_of(*array, name);
    const ContiguousInput<double> values(*array);
    require_finite_rows(values.data(), n, 3, name);
  }
}

} // namespace waveiso::python
