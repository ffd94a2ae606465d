// first_root(): the first root in [0, 1] of Bernstein polynomials by any of the four root
// finders of the paper (§3.3, Table 2).
#include <cstring>
#include <string>

#include <nanobind/stl/string.h>

#include "array_args.h"
#include "bindings.h"
#include "errors.h"
#include "names.h"
#include "root_outputs.h"

namespace waveiso::python {

namespace {

template <RootFinder R, int N, class T>
void first_roots(const T* coeffs, size_t n, const RootOptions<T>& opt, int8_t* status, T* s) {
  for (size_t i = 0; i < n; ++i) {
    Bernstein<N, T> g;
    std::memcpy(g.c, coeffs + i * (N + 1), sizeof(g.c));
    store_root(find_first_root<R>(g, opt), status[i], s[i]);
  }
}

// The degrees that compositions produce: 3, 6, 9 (= 3 x spline degree).
int polynomial_degree_of(const InputArray& coeffs) {
  const bool ok = coeffs.ndim() == 2 && (coeffs.shape(1) == 4 || coeffs.shape(1) == 7 ||
                                         coeffs.shape(1) == 10);
  if (!ok)
    throw_value_error("coeffs: expected shape (n, 4), (n, 7) or (n, 10) (Bernstein coefficients "
                      "of degree 3, 6 or 9), got ", shape_string(coeffs));
  return static_cast<int>(coeffs.shape(1)) - 1;
}

nb::object first_root(const InputArray& coeffs, const std::string& rootfinder, int iterations,
                      double tolerance, nb::handle dtype) {
  const int degree = polynomial_degree_of(coeffs);
  float_type_of(coeffs, "coeffs");
  const RootFinder finder = parse_root_finder(rootfinder);
  const ScalarType type = parse_dtype(dtype);
  const size_t n = coeffs.shape(0);
  return with_scalar(type, [&](auto t) {
    using T = typename decltype(t)::type;
    const RootOptions<T> opt = make_root_options<T>(iterations, tolerance);
    const ContiguousInput<T> g(coeffs);
    OutputArray<int8_t> status = new_output<int8_t>({n});
    OutputArray<T> s = new_output<T>({n});
    with_degree(degree / 3, [&](auto d) {
      with_root_finder(finder, [&](auto r) {
        nb::gil_scoped_release release;
        first_roots<decltype(r)::value, 3 * decltype(d)::value>(g.data(), n, opt, status.data(),
                                                                s.data());
      });
    });
    return nb::make_tuple(status, s);
  });
}

} // namespace

void bind_roots(nb::module_& m) {
  m.def("first_root", &first_root, nb::arg("coeffs"), nb::arg("rootfinder") = "lr81",
        nb::arg("iterations") = 5, nb::arg("tolerance") = 0.0, nb::arg("dtype") = "float64",
        nb::sig("def first_root(coeffs: numpy.typing.NDArray[numpy.floating], "
                "rootfinder: str = 'lr81', iterations: int = 5, tolerance: float = 0.0, "
                "dtype: numpy.typing.DTypeLike = 'float64') "
                "-> tuple[numpy.typing.NDArray[numpy.int8], "
                "numpy.typing.NDArray[numpy.floating]]"),
        R"doc(First root in [0, 1] of each Bernstein polynomial.

Args:
    coeffs: float32 or float64 array of shape (n, N+1), the Bernstein coefficients of
        polynomials of degree N = 3, 6 or 9 on s in [0, 1] (what compose returns).
        Rows holding NaN or infinity give status INVALID.
    rootfinder: "lr81" (Lane & Riesenfeld: split at the control polygon's first crossing),
        "mr07" (Mørken & Reimers: knot insertion, capped by its knot storage; its hits are
        not certified, see include/waveiso/roots/mr07.h),
        "rf" (isolation by subdivision, then regula falsi with bisection) or
        "sturm" (Sturm sequence and bisection, in power form). Case-insensitive.
    iterations: fixed iteration count, 0..MAX_ITERATIONS (the paper's mode; an iteration is one
        split, knot insertion, refinement or bisection step of the finder).
    tolerance: if > 0, iterate instead until the finder's error estimate in s is below it
        (up to MAX_ITERATIONS).
    dtype: compute precision, float32 or float64; coefficients of the other type are converted.

Returns:
    (status, s): int8 array of MISS / HIT / INVALID, and the roots (dtype `dtype`), NaN where
    the status is not HIT. A hit is the first root up to the finder's accuracy; tangential
    contacts may be reported either way.)doc");
}

} // namespace waveiso::python
