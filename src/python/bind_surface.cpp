// waveiso._core.Surface: a single algebraic surface in a box (src/core/surface.h) and its
// renderers, CPU (src/cpu/surface_render.h) and CUDA (src/cuda/cuda_surface.h), by our method or
// the frustum form [RS08].
//
// The coefficients come as a float64 array c[i][j][k] of x^i y^j z^k (waveiso.AlgebraicSurface
// parses expressions into it); renders run with the GIL released, one at a time per Surface (a
// mutex guards the thread pool), and return the frame's buffers as numpy arrays owned by one
// capsule, as Renderer.render does. waveiso.AlgebraicSurface (python/waveiso/surface.py) wraps
// this class with the public signature and the Frame type.
#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include "../core/surface.h"
#include "../cpu/surface_render.h"
#include "../cuda/cuda_surface.h"
#include "array_args.h"
#include "bindings.h"
#include "errors.h"
#include "names.h"
#include "root_outputs.h"
#include "scene_args.h"
#include "thread_count.h"

namespace waveiso::python {

namespace {

// "auto": default_composition (surface_render.h).
inline constexpr std::array<std::pair<std::string_view, int>, 3> kSurfaceCompositions{{
    {"auto", -1},
    {"homogeneous", int(SurfaceComposition::kHomogeneous)},
    {"tensor", int(SurfaceComposition::kTensor)},
}};
inline constexpr std::array<std::pair<std::string_view, SurfaceMethod>, 2> kSurfaceMethods{{
    {"exact", SurfaceMethod::kExact},
    {"frustum", SurfaceMethod::kFrustum},
}};

std::string_view composition_name(SurfaceComposition c) {
  return c == SurfaceComposition::kHomogeneous ? "homogeneous" : "tensor";
}

class SurfaceObject {
 public:
  SurfaceObject(nb::handle coefficients, nb::handle lo_arg, nb::handle hi_arg, int threads)
      : m_threads(threads) {
    require_threads(threads);
    const Vec3<double> lo = parse_vec3(lo_arg, "box", "(x0, y0, z0)");
    const Vec3<double> hi = parse_vec3(hi_arg, "box", "(x1, y1, z1)");
    InputArray a;
    if (!nb::try_cast(coefficients, a) || a.dtype() != nb::dtype<double>())
      throw_type_error("coefficients: expected a float64 numpy array c[i][j][k], got ",
                       nb::cast<std::string>(nb::repr(coefficients)));
    if (a.ndim() != 3) throw_value_error("coefficients: expected 3 axes (x, y, z), got shape ", shape_string(a));
    int shape[3];
    for (int i = 0; i < 3; ++i) {
      if (a.shape(i) < 1 || a.shape(i) > size_t(kMaxAxisDegree + 1))
        throw_value_error("coefficients: expected 1..", kMaxAxisDegree + 1,
                          " entries per axis (degree 0..", kMaxAxisDegree, "), got shape ", shape_string(a));
      shape[i] = int(a.shape(i));
    }
    const ContiguousInput<double> data(a);
    m_surface.emplace(data.data(), shape, lo, hi);
  }

  const AlgebraicSurface& surface() const { return *m_surface; }

  nb::tuple render(nb::handle eye, nb::handle target, nb::handle up, double fov_y, int width, int height,
                   const std::string& rootfinder, const std::string& composition, const std::string& method,
                   std::optional<int> iterations_arg, std::optional<double> tolerance_arg,
                   std::optional<int> threads_arg, const std::string& backend_name, nb::handle before_work) {
    const Camera camera{parse_vec3(eye, "eye", "(x, y, z)"), parse_vec3(target, "target", "(x, y, z)"),
                        parse_vec3(up, "up", "(x, y, z)"), fov_y, width, height};
    require_camera(camera);
    SurfaceSettings settings;
    settings.root_finder = parse_root_finder(rootfinder);
    settings.method = parse_name(kSurfaceMethods, "method", method);
    const int c = parse_name(kSurfaceCompositions, "composition", composition);
    if (c >= 0) settings.composition = SurfaceComposition(c);
    // checked like every root-finder option; None keeps the defaults (SurfaceSettings)
    const RootOptions<float> opt = make_root_options<float>(iterations_arg.value_or(0),
                                                            tolerance_arg.value_or(double(settings.tolerance)));
    settings.iterations = iterations_arg ? opt.iterations : -1;
    settings.tolerance = opt.tolerance;
    const int threads = threads_arg.value_or(m_threads);
    require_threads(threads);
    const Backend backend = parse_name(kBackends, "backend", backend_name);
    if (backend == Backend::kCuda && threads_arg)
      throw_value_error("threads: the cuda backend has no thread count, got ", *threads_arg);

    if (!before_work.is_none()) before_work(); // as Renderer.render's (bind_render.cpp)
    auto frame = std::make_unique<SurfaceFrame>();
    int threads_used = 0;
    CudaTimings cuda_times;
    {
      nb::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(m_mutex);
      if (backend == Backend::kCuda) {
        *frame = m_cuda.render(*m_surface, camera, settings, &cuda_times);
      } else {
        if (!m_renderer || m_renderer_threads != threads) {
          m_renderer = std::make_unique<CpuSurfaceRenderer>(threads);
          m_renderer_threads = threads;
        }
        threads_used = m_renderer->threads();
        *frame = m_renderer->render(*m_surface, camera, settings);
      }
    }

    const Frame& f = frame->frame;
    const SurfaceView& s = m_surface->view();
    nb::dict stats;
    stats["backend"] = std::string(name_of(kBackends, backend));
    if (backend == Backend::kCuda) {
      stats["device"] = cuda_status().device;
      stats["kernel_ms"] = cuda_times.kernel_ms;
      stats["download_ms"] = cuda_times.download_ms;
    }
    stats["render_ms"] = f.render_ms;
    stats["setup_ms"] = frame->setup_ms;
    stats["rays"] = f.rays;
    stats["box_rays"] = frame->box_rays;
    stats["hits"] = f.hits;
    stats["mrays_per_s"] = f.render_ms > 0 ? double(f.rays) / f.render_ms / 1e3 : 0.0;
    stats["threads"] = threads_used;
    stats["width"] = width;
    stats["height"] = height;
    stats["degree"] = frame->degree;
    stats["surface_degree"] = s.degree;
    stats["axis_degrees"] = nb::make_tuple(s.axis_degree[0], s.axis_degree[1], s.axis_degree[2]);
    stats["method"] = std::string(name_of(kSurfaceMethods, settings.method));
    stats["composition"] = settings.method == SurfaceMethod::kExact
                               ? nb::object(nb::str(composition_name(frame->composition).data()))
                               : nb::none();
    stats["rootfinder"] = std::string(name_of(kRootFinders, settings.root_finder));
    stats["iterations"] = frame->iterations;
    stats["tolerance"] = double(settings.tolerance);
    stats["root_iterations"] = frame->root_iterations;

    const size_t h = size_t(height), w = size_t(width);
    SurfaceFrame* owned = frame.release();
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<SurfaceFrame*>(p); });
    OutputArray<float> depth(owned->frame.depth.data(), {h, w}, owner);
    OutputArray<float> normal(owned->frame.normal.data(), {h, w, 3}, owner);
    OutputArray<std::uint8_t> image(owned->frame.rgba.data(), {h, w, 4}, owner);
    OutputArray<std::uint8_t> level(owned->frame.level.data(), {h, w}, owner);
    return nb::make_tuple(depth, normal, image, level, stats);
  }

 private:
  std::optional<AlgebraicSurface> m_surface;
  int m_threads;
  std::mutex m_mutex; // guards the renderers
  std::unique_ptr<CpuSurfaceRenderer> m_renderer;
  CudaSurfaceRenderer m_cuda; // touches no device until its first render
  int m_renderer_threads = -1;
};

nb::tuple names_tuple(const auto& table) {
  nb::list names;
  for (const auto& entry : table) names.append(nb::str(entry.first.data(), entry.first.size()));
  return nb::tuple(names);
}

} // namespace

void bind_surface(nb::module_& m) {
  m.attr("SURFACE_METHODS") = names_tuple(kSurfaceMethods);
  m.attr("SURFACE_COMPOSITIONS") = names_tuple(kSurfaceCompositions);
  m.attr("MAX_AXIS_DEGREE") = kMaxAxisDegree;

  nb::class_<SurfaceObject>(m, "Surface", R"doc(A single algebraic surface in a box (use waveiso.AlgebraicSurface).

Surface(coefficients, lo, hi, threads=0): coefficients a float64 array c[i][j][k] of x^i y^j z^k,
1..MAX_AXIS_DEGREE+1 entries per axis; the box [lo, hi]. ValueError for a bad shape, a NaN or
infinite coefficient, an empty box or a constant polynomial.)doc")
      .def(nb::init<nb::handle, nb::handle, nb::handle, int>(), nb::arg("coefficients"), nb::arg("lo"),
           nb::arg("hi"), nb::arg("threads") = 0,
           nb::sig("def __init__(self, coefficients: numpy.typing.NDArray[numpy.float64], "
                   "lo: typing.Sequence[float], hi: typing.Sequence[float], threads: int = 0) -> None"))
      .def_prop_ro("degree", [](const SurfaceObject& s) { return s.surface().view().degree; },
                   "Total degree d: the degree of the surface's polynomial along any ray.")
      .def_prop_ro("axis_degrees", [](const SurfaceObject& s) {
        const SurfaceView& v = s.surface().view();
        return nb::make_tuple(v.axis_degree[0], v.axis_degree[1], v.axis_degree[2]);
      }, nb::sig("def axis_degrees(self) -> tuple[int, int, int]"), "Highest exponent of x, y and z.")
      .def("render", &SurfaceObject::render, nb::arg("eye"), nb::arg("target"), nb::arg("up"), nb::arg("fov_y"),
           nb::arg("width"), nb::arg("height"), nb::arg("rootfinder") = "lr81", nb::arg("composition") = "auto",
           nb::arg("method") = "exact", nb::arg("iterations") = nb::none(), nb::arg("tolerance") = nb::none(),
           nb::arg("threads") = nb::none(), nb::arg("backend") = "cpu", nb::arg("before_work") = nb::none(),
           nb::sig("def render(self, eye: typing.Sequence[float], target: typing.Sequence[float], "
                   "up: typing.Sequence[float], fov_y: float, width: int, height: int, "
                   "rootfinder: str = 'lr81', composition: str = 'auto', method: str = 'exact', "
                   "iterations: int | None = None, tolerance: float | None = None, threads: int | None = None, "
                   "backend: str = 'cpu', before_work: typing.Callable[[], None] | None = None) "
                   "-> tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.float32], "
                   "numpy.typing.NDArray[numpy.uint8], numpy.typing.NDArray[numpy.uint8], "
                   "dict[str, typing.Any]]"),
           "Render one frame: (depth (H, W) float32, normal (H, W, 3) float32, image (H, W, 4) uint8, "
           "level (H, W) uint8, stats dict). Arguments as for waveiso.AlgebraicSurface.render; before_work() is "
           "called once the arguments are valid, before the frame is made.");
}

} // namespace waveiso::python
