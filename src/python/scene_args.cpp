#include "scene_args.h"

#include <cmath>

#include "errors.h"
#include "scene_objects.h"

namespace waveiso::python {

std::string vec3_string(const Vec3<double>& v) { return concat("(", v.x, ", ", v.y, ", ", v.z, ")"); }

Vec3<double> parse_vec3(nb::handle value, std::string_view name, std::string_view components) {
  const std::string found = nb::cast<std::string>(nb::repr(value));
  if (nb::isinstance<nb::str>(value) || nb::isinstance<nb::bytes>(value) ||
      !PySequence_Check(value.ptr()))
    throw_type_error(name, ": expected 3 numbers ", components, ", got ", found);
  const Py_ssize_t n = PySequence_Size(value.ptr());
  if (n < 0) {
    PyErr_Clear();
    throw_type_error(name, ": expected 3 numbers ", components, ", got ", found);
  }
  if (n != 3) throw_value_error(name, ": expected 3 numbers ", components, ", got ", n, ": ", found);
  Vec3<double> v{};
  for (int a = 0; a < 3; ++a) {
    nb::object item = nb::steal(PySequence_GetItem(value.ptr(), a));
    if (!item.is_valid()) {
      PyErr_Clear();
      throw_type_error(name, ": expected 3 numbers ", components, ", got ", found);
    }
    // Real numbers only: bools and strings are rejected rather than silently read as numbers.
    if (nb::isinstance<nb::bool_>(item) || nb::isinstance<nb::str>(item) ||
        !nb::try_cast<double>(item, v[a]))
      throw_type_error(name, ": expected 3 numbers ", components, ", got ", found);
  }
  if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
    throw_value_error(name, ": expected 3 finite numbers ", components, ", got ", vec3_string(v));
  return v;
}

std::optional<std::string> camera_problem_message(const Camera& camera) {
  if (camera.width > kMaxImageSide || camera.height > kMaxImageSide)
    return concat("image size ", camera.width, "x", camera.height, " exceeds ", kMaxImageSide,
                  " pixels per side");
  if (camera.width <= 0 || camera.height <= 0)
    return concat("image size must be positive, got ", camera.width, "x", camera.height);
  if (const char* problem = camera_problem(camera)) {
    std::string message = problem;
    if (!(camera.fov_y_degrees > 0.0 && camera.fov_y_degrees < 180.0))
      message += concat(", got ", camera.fov_y_degrees);
    else
      message += concat(" (eye ", vec3_string(camera.eye), ", target ", vec3_string(camera.target),
                        ", up ", vec3_string(camera.up), ")");
    return message;
  }
  return std::nullopt;
}

void require_camera(const Camera& camera) {
  if (auto problem = camera_problem_message(camera)) throw_value_error("camera: ", *problem);
}

} // namespace waveiso::python
