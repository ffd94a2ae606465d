// waveiso.Volume: a voxel volume ready to render (src/core/volume.h) — samples of shape
// (nz, ny, nx) in uint8, uint16, int16, float32 or float64 with their world placement
// (DESIGN §1: sample (i, j, k) sits at origin + (i·sx, j·sy, k·sz)).
//
// The samples are converted once into the padded float32 coefficient grid (scene/grid.h), with
// the GIL released; the numpy array is not referenced afterwards.
#include <chrono>
#include <climits>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "../core/float32_precision.h"
#include "array_args.h"
#include "bindings.h"
#include "errors.h"
#include "scene_args.h"
#include "scene_objects.h"

namespace waveiso::python {

namespace {

// The array argument as a CPU ndarray of one of the five sample types; TypeError otherwise.
InputArray as_sample_array(nb::handle array) {
  InputArray a;
  if (!nb::try_cast(array, a)) {
    std::string found = Py_TYPE(array.ptr())->tp_name;
    const nb::object ndarray = nb::module_::import_("numpy").attr("ndarray");
    if (!nb::isinstance(array, ndarray) && nb::hasattr(array, "dtype")) {
      // an array-like that is no buffer (an h5py dataset, a zarr array): it reads into one
      found = concat(found, " (not a numpy array: pass numpy.asarray(...) of it)");
    } else if (nb::hasattr(array, "dtype")) {
      const nb::object dtype = array.attr("dtype");
      const bool native = nb::cast<bool>(dtype.attr("isnative"));
      found = concat("an array of dtype ", nb::cast<std::string>(nb::str(dtype)),
                     native ? " (not a numeric sample type)"
                            : " (non-native byte order: convert with .astype(array.dtype.newbyteorder('=')))");
    }
    throw_type_error("array: expected a numpy array of shape (nz, ny, nx) and dtype ",
                     kVolumeDtypes, ", got ", found);
  }
  const nb::dlpack::dtype d = a.dtype();
  const bool supported = d == nb::dtype<std::uint8_t>() || d == nb::dtype<std::uint16_t>() ||
                         d == nb::dtype<std::int16_t>() || d == nb::dtype<float>() ||
                         d == nb::dtype<double>();
  if (!supported)
    throw_type_error("array: expected dtype ", kVolumeDtypes, ", got ", dtype_name(a),
                     " (convert explicitly, e.g. with .astype(numpy.float32))");
  if (a.ndim() != 3)
    throw_value_error("array: expected shape (nz, ny, nx), got ", shape_string(a));
  for (size_t i = 0; i < 3; ++i) {
    if (a.shape(i) < 2)
      throw_value_error("array: expected at least 2 samples along every axis of (nz, ny, nx), got ",
                        shape_string(a));
    if (a.shape(i) > static_cast<size_t>(INT_MAX))
      throw_value_error("array: axis too long for the renderer, got shape ", shape_string(a));
  }
  return a;
}

template <class Sample>
Volume volume_from(const InputArray& a, const Vec3<double>& spacing, const Vec3<double>& origin) {
  const int nx = static_cast<int>(a.shape(2)), ny = static_cast<int>(a.shape(1)),
            nz = static_cast<int>(a.shape(0));
  return Volume::from_samples(static_cast<const Sample*>(a.data()), nx, ny, nz, spacing, origin);
}

void init_volume(VolumeObject* self, nb::handle array, nb::handle spacing_arg,
                 nb::handle origin_arg) {
  const Vec3<double> spacing =
      spacing_arg.is_none() ? Vec3<double>{1.0, 1.0, 1.0} : parse_vec3(spacing_arg, "spacing", "(sx, sy, sz)");
  if (!(spacing.x > 0 && spacing.y > 0 && spacing.z > 0))
    throw_value_error("spacing: expected 3 finite numbers > 0 (sx, sy, sz), got ",
                      vec3_string(spacing));
  const Vec3<double> origin =
      origin_arg.is_none() ? Vec3<double>{0.0, 0.0, 0.0} : parse_vec3(origin_arg, "origin", "(ox, oy, oz)");
  InputArray a = as_sample_array(array);
  nb::object contiguous; // keeps a C-ordered copy of a strided view alive while converting
  if (!is_c_contiguous(a)) {
    contiguous = nb::module_::import_("numpy").attr("ascontiguousarray")(array);
    a = nb::cast<InputArray>(contiguous);
  }
  const nb::dlpack::dtype d = a.dtype();
  std::string dtype = dtype_name(a);
  const auto start = std::chrono::steady_clock::now();
  std::shared_ptr<const Volume> volume;
  {
    nb::gil_scoped_release release;
    if (d == nb::dtype<std::uint8_t>()) volume = std::make_shared<Volume>(volume_from<std::uint8_t>(a, spacing, origin));
    else if (d == nb::dtype<std::uint16_t>()) volume = std::make_shared<Volume>(volume_from<std::uint16_t>(a, spacing, origin));
    else if (d == nb::dtype<std::int16_t>()) volume = std::make_shared<Volume>(volume_from<std::int16_t>(a, spacing, origin));
    else if (d == nb::dtype<float>()) volume = std::make_shared<Volume>(volume_from<float>(a, spacing, origin));
    else volume = std::make_shared<Volume>(volume_from<double>(a, spacing, origin));
  }
  const std::chrono::duration<double, std::milli> elapsed = std::chrono::steady_clock::now() - start;
  std::string note = d == nb::dtype<double>() ? float32_precision_note(volume->min_value(), volume->max_value())
                                              : std::string();
  new (self) VolumeObject{std::move(volume), std::move(dtype), elapsed.count(), std::move(note)};
}

nb::tuple vec3_tuple(const Vec3<double>& v) { return nb::make_tuple(v.x, v.y, v.z); }

// World-space corner of sample (nx-1, ny-1, nz-1).
Vec3<double> upper_corner(const Volume& v) {
  Vec3<double> c;
  for (int a = 0; a < 3; ++a) c[a] = v.origin()[a] + (v.size(a) - 1) * v.spacing()[a];
  return c;
}

std::string volume_repr(const VolumeObject& self) {
  const Volume& v = *self.volume;
  return concat("waveiso.Volume(shape=(", v.size(2), ", ", v.size(1), ", ", v.size(0),
                "), dtype=", self.dtype, ", spacing=", vec3_string(v.spacing()),
                ", origin=", vec3_string(v.origin()), ", range=[", v.min_value(), ", ",
                v.max_value(), "])");
}

} // namespace

void bind_volume(nb::module_& m) {
  nb::class_<VolumeObject>(m, "Volume", R"doc(A voxel volume ready to render.

Volume(array, spacing=(1, 1, 1), origin=(0, 0, 0))

Args:
    array: numpy array of shape (nz, ny, nx), x fastest, of dtype uint8, uint16, int16,
        float32 or float64, at least 2 samples along every axis, every sample finite. The
        samples are the coefficients of the B-spline (DESIGN §1); they are converted once to
        float32 (the array is not referenced afterwards; strided views are fine).
    spacing: (sx, sy, sz), world distance between neighbouring samples along x, y, z (> 0);
        None: (1, 1, 1).
    origin: (ox, oy, oz), world position of sample (0, 0, 0); None: (0, 0, 0).

Sample (i, j, k) sits at world point origin + (i*sx, j*sy, k*sz). TypeError for an
unsupported dtype, ValueError for a bad shape, spacing or origin or a NaN/infinite sample
(the message names its index).)doc")
      // .none(): nanobind would refuse None with its list of signatures, before our one-line errors
      .def("__init__", &init_volume, nb::arg("array").none(),
           nb::arg("spacing").none() = nb::make_tuple(1.0, 1.0, 1.0),
           nb::arg("origin").none() = nb::make_tuple(0.0, 0.0, 0.0),
           nb::sig("def __init__(self, array: numpy.typing.NDArray[typing.Any], "
                   "spacing: tuple[float, float, float] | None = (1.0, 1.0, 1.0), "
                   "origin: tuple[float, float, float] | None = (0.0, 0.0, 0.0)) -> None"))
      .def_prop_ro("shape", [](const VolumeObject& s) {
        return nb::make_tuple(s.volume->size(2), s.volume->size(1), s.volume->size(0));
      }, nb::sig("def shape(self) -> tuple[int, int, int]"), "(nz, ny, nx), as the array had it.")
      .def_prop_ro("dtype", [](const VolumeObject& s) { return s.dtype; },
                   "numpy name of the samples' dtype (the grid itself is float32).")
      .def_prop_ro("spacing", [](const VolumeObject& s) { return vec3_tuple(s.volume->spacing()); },
                   nb::sig("def spacing(self) -> tuple[float, float, float]"), "(sx, sy, sz)")
      .def_prop_ro("origin", [](const VolumeObject& s) { return vec3_tuple(s.volume->origin()); },
                   nb::sig("def origin(self) -> tuple[float, float, float]"), "(ox, oy, oz)")
      .def_prop_ro("bounds", [](const VolumeObject& s) {
        return nb::make_tuple(vec3_tuple(s.volume->origin()), vec3_tuple(upper_corner(*s.volume)));
      }, nb::sig("def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]"),
         "World-space box of the samples, ((x0, y0, z0), (x1, y1, z1)): the field's domain.")
      .def_prop_ro("value_range", [](const VolumeObject& s) {
        return nb::make_tuple(double(s.volume->min_value()), double(s.volume->max_value()));
      }, nb::sig("def value_range(self) -> tuple[float, float]"),
         "(min, max) of the samples (after conversion to float32). The field of every degree "
         "lies in this range, so an isovalue outside it has an empty surface.")
      .def_prop_ro("nbytes", [](const VolumeObject& s) { return s.volume->memory_bytes(); },
                   "Bytes of the padded float32 coefficient grid.")
      .def_prop_ro("build_ms", [](const VolumeObject& s) { return s.build_ms; },
                   "Milliseconds spent validating and converting the samples.")
      .def_prop_ro("_precision_note", [](const VolumeObject& s) { return s.precision_note; },
                   "For float64 samples that float32 resolves in fewer than 2^16 steps across their "
                   "range: why, and what to do (Renderer warns with it); else empty.")
      .def("__repr__", &volume_repr);
}

} // namespace waveiso::python
