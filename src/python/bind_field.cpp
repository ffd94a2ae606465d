// evaluate(): the tensor-product B-spline field of a volume and its analytic gradient at
// index-space points (DESIGN §1, §2), computed in double through the same per-cell Bernstein
// polynomials that the renderer intersects.
#include <tuple>

#include <nanobind/stl/tuple.h>

#include "array_args.h"
#include "bindings.h"
#include "errors.h"
#include "names.h"
#include "volume_cells.h"

namespace waveiso::python {

namespace {

template <int D, class V>
void evaluate_points(const VolumeView<V>& volume, const double* points, size_t n, double* values,
                     double* gradients) {
  for (size_t p = 0; p < n; ++p) {
    const double* x = points + 3 * p;
    const AxisCell cx = locate_on_axis<D>(x[0], volume.nx);
    const AxisCell cy = locate_on_axis<D>(x[1], volume.ny);
    const AxisCell cz = locate_on_axis<D>(x[2], volume.nz);
    const BernsteinCell<D, double> cell =
        to_bernstein(gather_cell<D, double>(volume, cx.first, cy.first, cz.first));
    const ValueAndGradient<double> r = evaluate_with_gradient(cell, cx.u, cy.u, cz.u);
    values[p] = r.value;
    for (int a = 0; a < 3; ++a) gradients[3 * p + a] = r.gradient[a];
  }
}

// The field is defined on the box [0, n-1] per axis (DESIGN §1); outside it is an error rather
// than an extrapolation, so that an axis-order mistake in the caller cannot pass unnoticed.
void require_inside_box(const double* points, size_t n, const int64_t (&extent)[3]) {
  for (size_t p = 0; p < n; ++p) {
    const double* x = points + 3 * p;
    for (int a = 0; a < 3; ++a) {
      if (x[a] >= 0.0 && x[a] <= static_cast<double>(extent[a] - 1)) continue;
      throw_value_error("points: expected (x, y, z) inside the index box [0, ", extent[0] - 1,
                        "] x [0, ", extent[1] - 1, "] x [0, ", extent[2] - 1, "], got points[",
                        p, "] = (", x[0], ", ", x[1], ", ", x[2], ")");
    }
  }
}

std::tuple<OutputArray<double>, OutputArray<double>> evaluate(const InputArray& volume,
                                                              const InputArray& points,
                                                              int degree) {
  require_degree(degree);
  require_shape(volume, "volume", {kAnyExtent, kAnyExtent, kAnyExtent}, "(nz, ny, nx)");
  const ScalarType volume_type = float_type_of(volume, "volume");
  const int64_t extent[3] = {static_cast<int64_t>(volume.shape(2)),
                             static_cast<int64_t>(volume.shape(1)),
                             static_cast<int64_t>(volume.shape(0))};
  if (volume.size() == 0)
    throw_value_error("volume: expected at least one sample per axis, got shape ",
                      shape_string(volume));
  require_shape(points, "points", {kAnyExtent, 3}, "(x, y, z per row)");
  float_type_of(points, "points");
  const size_t n = points.shape(0);
  const ContiguousInput<double> p(points);
  require_finite_rows(p.data(), n, 3, "points");
  require_inside_box(p.data(), n, extent);

  OutputArray<double> values = new_output<double>({n});
  OutputArray<double> gradients = new_output<double>({n, 3});
  with_scalar(volume_type, [&](auto v) {
    using V = typename decltype(v)::type;
    const ContiguousInput<V> samples(volume);
    const VolumeView<V> view{samples.data(), extent[0], extent[1], extent[2]};
    with_degree(degree, [&](auto d) {
      nb::gil_scoped_release release;
      evaluate_points<decltype(d)::value>(view, p.data(), n, values.data(), gradients.data());
    });
  });
  return {values, gradients};
}

} // namespace

void bind_field(nb::module_& m) {
  m.def("evaluate", &evaluate, nb::arg("volume"), nb::arg("points"), nb::arg("degree"),
        nb::sig("def evaluate(volume: numpy.typing.NDArray[numpy.floating], "
                "points: numpy.typing.NDArray[numpy.floating], degree: int) -> "
                "tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]"),
        R"doc(Evaluate the B-spline field of a volume and its gradient at index-space points.

The samples are the coefficients of a uniform tensor-product B-spline of the given degree
(1 tri-linear, 2 tri-quadratic, 3 tri-cubic), clamped at the borders; the result equals
``scipy.ndimage.map_coordinates(volume, points[:, ::-1].T, order=degree, prefilter=False,
mode="nearest")``. Computed in float64 through the per-cell Bernstein polynomials.

Args:
    volume: float32 or float64 array of shape (nz, ny, nx), x fastest. Used in place when
        C-contiguous, copied once otherwise.
    points: float32 or float64 array of shape (n, 3), rows (x, y, z) in index space. Every point
        must be finite and lie in the box [0, nx-1] x [0, ny-1] x [0, nz-1] (ValueError
        otherwise: the field is not extrapolated).
    degree: 1, 2 or 3.

Returns:
    (values, gradients): float64 arrays of shape (n,) and (n, 3), the gradient as
    (d/dx, d/dy, d/dz) in index-space units. Where the gradient is discontinuous (degree 1 on
    sample planes) it is that of the cell on the upper side, except on the upper face of the
    box, where it is that of the last cell inside.)doc");
}

} // namespace waveiso::python
