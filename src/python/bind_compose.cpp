// compose(): each cell's polynomial along its segment as a univariate Bernstein polynomial
// (paper §3.2, eq. 3, Table 1), by any of the five composition methods.
#include <string>

#include <nanobind/stl/string.h>

#include "array_args.h"
#include "bindings.h"
#include "cell_inputs.h"
#include "errors.h"
#include "names.h"

namespace waveiso::python {

namespace {

// The core returns kCellScale3<D> * (f - iso) (the scale saves multiplications, cell.h); Python
// gets f - iso itself, at the cost of one division per coefficient here.
template <Composition C, int D, class T>
void compose_cells(const CellInputs<T>& in, T iso, T* out) {
  constexpr int kCoeffs = 3 * D + 1;
  const T scale = T(kCellScale3<D>);
  for (size_t i = 0; i < in.count; ++i) {
    const Bernstein<3 * D, T> g = compose_bernstein<C>(in.template cell<D>(i), in.segment(i), iso);
    for (int m = 0; m < kCoeffs; ++m) out[i * kCoeffs + m] = g[m] / scale;
  }
}

nb::object compose(const InputArray& cells, const InputArray& u0, const InputArray& u1,
                   double iso, int degree, const std::string& composition, nb::handle dtype) {
  require_cell_inputs(cells, u0, u1, degree);
  require_finite(iso, "iso");
  const Composition method = parse_composition(composition);
  const ScalarType type = parse_dtype(dtype);
  const size_t n = cells.shape(0);
  return with_scalar(type, [&](auto t) {
    using T = typename decltype(t)::type;
    const CellInputs<T> in(cells, u0, u1);
    OutputArray<T> out = new_output<T>({n, static_cast<size_t>(3 * degree + 1)});
    with_degree(degree, [&](auto d) {
      with_composition(method, [&](auto c) {
        nb::gil_scoped_release release;
        compose_cells<decltype(c)::value, decltype(d)::value>(in, static_cast<T>(iso), out.data());
      });
    });
    return nb::cast(out);
  });
}

} // namespace

void bind_compose(nb::module_& m) {
  m.def("compose", &compose, nb::arg("cells"), nb::arg("u0"), nb::arg("u1"), nb::arg("iso"),
        nb::arg("degree"), nb::arg("composition") = "sb2", nb::arg("dtype") = "float64",
        nb::sig("def compose(cells: numpy.typing.NDArray[numpy.floating], "
                "u0: numpy.typing.NDArray[numpy.floating], "
                "u1: numpy.typing.NDArray[numpy.floating], "
                "iso: float, degree: int, composition: str = 'sb2', "
                "dtype: numpy.typing.DTypeLike = 'float64') "
                "-> numpy.typing.NDArray[numpy.floating]"),
        R"doc(Compose each cell's polynomial with its segment: f(s) - iso in Bernstein form.

For cell i, the segment runs from local coordinates u0[i] (s = 0) to u1[i] (s = 1); the cell's
trivariate polynomial restricted to it is a univariate polynomial f of degree 3*degree in s.
Returned are the Bernstein coefficients of f(s) - iso on s in [0, 1]. (The core computes
kCellScale^3 * (f - iso), which has the same roots; the scale, 1, 8 or 216 for degree 1, 2, 3, is
divided out here, one rounding per coefficient.)

Args:
    cells: float32 or float64 array of shape (n, d+1, d+1, d+1): the B-spline coefficients each
        cell reads, indexed [cell, x, y, z] (see waveiso.cells.gather).
    u0, u1: arrays of shape (n, 3), finite local (x, y, z) coordinates of the segment ends,
        normally in [0, 1] (outside it the cell's polynomial is extended).
    iso: the isovalue (finite).
    degree: the B-spline degree d, 1, 2 or 3.
    composition: "naive", "pf", "sb0", "sb1" or "sb2" (paper Table 1; case-insensitive).
    dtype: compute precision, float32 or float64; inputs of the other type are converted once.

Returns:
    Array of shape (n, 3*d+1) of dtype `dtype`.)doc");
}

} // namespace waveiso::python
