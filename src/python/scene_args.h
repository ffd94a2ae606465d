// Arguments of the renderer's Python API that are not arrays: 3-vectors (spacing, origin, eye,
// target, up) and cameras, each validated with a message that names the argument, the rule and
// the value found (errors.h).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <nanobind/nanobind.h>

#include "waveiso/math/vec3.h"
#include "waveiso/render/camera.h"

namespace waveiso::python {

namespace nb = nanobind;

// A sequence of exactly 3 real numbers (tuple, list, numpy array); `components` names them for
// the message, e.g. "(sx, sy, sz)". TypeError for a non-sequence or a non-number element,
// ValueError for the wrong length or a NaN/infinity.
Vec3<double> parse_vec3(nb::handle value, std::string_view name, std::string_view components);

// "(1, 2.5, 3)"
std::string vec3_string(const Vec3<double>& v);

// Why the camera cannot be rendered (DESIGN §1; camera_problem in render/camera.h, plus the
// renderer's image-size bound), or nothing when it can.
std::optional<std::string> camera_problem_message(const Camera& camera);

// ValueError "camera: <problem>" unless camera_problem_message(camera) is empty.
void require_camera(const Camera& camera);

} // namespace waveiso::python
