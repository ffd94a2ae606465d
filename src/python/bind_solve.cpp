// solve_cells(): composition and first root for many cells in one C++ loop, timed in C++. This
// is the per-cell work of the renderer (paper §3.2-3.3) without traversal, and what the demo
// measures for every composition x root finder pair (Tables 1 and 2).
#include <chrono>
#include <string>

#include <nanobind/stl/string.h>

#include "array_args.h"
#include "bindings.h"
#include "cell_inputs.h"
#include "errors.h"
#include "names.h"
#include "root_outputs.h"

namespace waveiso::python {

namespace {

// Returns the loop's wall time in milliseconds. Single-threaded: the figures are per core.
template <Composition C, RootFinder R, int D, class T>
double solve_all(const CellInputs<T>& in, T iso, const RootOptions<T>& opt, int8_t* status,
                 T* s) {
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < in.count; ++i) {
    const Bernstein<3 * D, T> g = compose_bernstein<C>(in.template cell<D>(i), in.segment(i), iso);
    store_root(find_first_root<R>(g, opt), status[i], s[i]);
  }
  const std::chrono::duration<double, std::milli> elapsed =
      std::chrono::steady_clock::now() - start;
  return elapsed.count();
}

nb::object solve_cells(const InputArray& cells, const InputArray& u0, const InputArray& u1,
                       double iso, int degree, const std::string& composition,
                       const std::string& rootfinder, int iterations, double tolerance,
                       nb::handle dtype) {
  require_cell_inputs(cells, u0, u1, degree);
  require_finite(iso, "iso");
  const Composition method = parse_composition(composition);
  const RootFinder finder = parse_root_finder(rootfinder);
  const ScalarType type = parse_dtype(dtype);
  const size_t n = cells.shape(0);
  return with_scalar(type, [&](auto t) {
    using T = typename decltype(t)::type;
    const RootOptions<T> opt = make_root_options<T>(iterations, tolerance);
    const CellInputs<T> in(cells, u0, u1);
    OutputArray<int8_t> status = new_output<int8_t>({n});
    OutputArray<T> s = new_output<T>({n});
    const double ms = with_degree(degree, [&](auto d) {
      return with_composition(method, [&](auto c) {
        return with_root_finder(finder, [&](auto r) {
          nb::gil_scoped_release release;
          return solve_all<decltype(c)::value, decltype(r)::value, decltype(d)::value>(
              in, static_cast<T>(iso), opt, status.data(), s.data());
        });
      });
    });
    return nb::make_tuple(status, s, ms);
  });
}

} // namespace

void bind_solve(nb::module_& m) {
  m.def("solve_cells", &solve_cells, nb::arg("cells"), nb::arg("u0"), nb::arg("u1"),
        nb::arg("iso"), nb::arg("degree"), nb::arg("composition") = "sb2",
        nb::arg("rootfinder") = "lr81", nb::arg("iterations") = 5, nb::arg("tolerance") = 0.0,
        nb::arg("dtype") = "float64",
        nb::sig("def solve_cells(cells: numpy.typing.NDArray[numpy.floating], "
                "u0: numpy.typing.NDArray[numpy.floating], "
                "u1: numpy.typing.NDArray[numpy.floating], "
                "iso: float, degree: int, composition: str = 'sb2', rootfinder: str = 'lr81', "
                "iterations: int = 5, tolerance: float = 0.0, "
                "dtype: numpy.typing.DTypeLike = 'float64') "
                "-> tuple[numpy.typing.NDArray[numpy.int8], "
                "numpy.typing.NDArray[numpy.floating], float]"),
        R"doc(First intersection of each cell's segment with the isosurface, timed in C++.

Equivalent to ``first_root(compose(cells, u0, u1, iso, degree, composition), rootfinder,
iterations, tolerance)`` (up to the scale factor that compose divides out, which does not move
roots), but in one loop in C++ with the GIL released, without intermediate arrays.

Args: as for compose and first_root.

Returns:
    (status, s, elapsed_ms): the per-cell MISS / HIT / INVALID codes (int8), the first roots in
    [0, 1] (dtype `dtype`, NaN where not HIT), and the wall time of the loop alone in
    milliseconds (single thread; input validation and conversion are not included).)doc");
}

} // namespace waveiso::python
