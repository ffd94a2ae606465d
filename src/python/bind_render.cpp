// waveiso._core.Renderer: the CPU renderer (src/cpu/render.h) and the CUDA renderer
// (src/cuda/cuda_backend.h) for one volume, with its octrees and wavelet hierarchies.
//
// One octree per degree is built on first use and cached (paper §3.4: the min/max tree depends
// on the degree through the cells' coefficient footprints), and so is its scene on the device
// for the CUDA backend, and one wavelet hierarchy per degree (its wavelets are the degree's
// B-splines) with the per-frame reconstruction state that makes consecutive multiresolution
// frames incremental. Builds and renders run with the GIL released, one at a time per Renderer
// (a mutex: the thread pool and the caches are shared).
// The frame's buffers are moved into a heap object that one capsule owns; depth, normal and
// image are numpy arrays over them, no copies. waveiso.Renderer (python/waveiso/render.py)
// wraps this class with the public signature, the Frame type and the backend choice.
#include <algorithm>
#include <array>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include "../cpu/render.h"
#include "../cuda/cuda_backend.h"
#include "../cuda/cuda_lod.h"
#include "array_args.h"
#include "bindings.h"
#include "errors.h"
#include "names.h"
#include "root_outputs.h"
#include "scene_args.h"
#include "scene_objects.h"
#include "thread_count.h"

namespace waveiso::python {

namespace {

inline constexpr std::array<std::pair<std::string_view, Method>, 2> kMethods{{
    {"exact", Method::kExact},
    {"sampling", Method::kSampling},
}};

// Bounds of the user-facing knobs. A sampling step so fine that a ray across the volume takes
// more than kMaxSamplesPerRay samples is a slip of the unit (a frame would take hours), refused
// with the count.
inline constexpr double kMinSamplingStep = 1e-3;  // voxels
inline constexpr double kMaxSamplesPerRay = 4e6;
inline constexpr int kMaxBisections = 40;

void require_leaf_cells(const char* name, int leaf_cells) {
  if (leaf_cells < 1 || leaf_cells > kMaxLeafCells)
    throw_value_error(name, ": expected 1..", kMaxLeafCells, " cells per octree leaf and axis, got ", leaf_cells);
}

// Length of the volume box's diagonal in units of the smallest spacing.
double diagonal_in_voxels(const Volume& v) {
  double sum = 0.0, smallest = INFINITY;
  for (int a = 0; a < 3; ++a) {
    const double extent = (v.size(a) - 1) * v.spacing()[a];
    sum += extent * extent;
    smallest = std::min(smallest, v.spacing()[a]);
  }
  return std::sqrt(sum) / smallest;
}

class RendererObject {
 public:
  // leaf_cells: b of the plain octrees, lod_leaf_cells: of the multiresolution traversal's.
  RendererObject(const VolumeObject& volume, int degree, int threads, int leaf_cells,
                 int lod_leaf_cells, std::optional<int> levels)
      : m_volume(volume.volume), m_volume_build_ms(volume.build_ms), m_degree(degree),
        m_leaf_cells(leaf_cells), m_lod_leaf_cells(lod_leaf_cells), m_threads(threads) {
    require_degree(degree);
    require_threads(threads);
    require_leaf_cells("leaf_cells", leaf_cells);
    require_leaf_cells("lod_leaf_cells", lod_leaf_cells);
    const int n[3] = {m_volume->size(0), m_volume->size(1), m_volume->size(2)};
    const int most = WaveletHierarchy::max_levels(n);
    m_levels_given = levels.has_value();
    m_levels = levels.value_or(WaveletHierarchy::default_levels(n, WaveletHierarchy::kDefaultChunk));
    if (m_levels < 0 || m_levels > most)
      throw_value_error("levels: expected 0..", most, " wavelet levels for a ", n[0], "x", n[1], "x",
                        n[2], " volume (2^levels <= longest side - 1), got ", m_levels);
  }

  int levels() const { return m_levels; }

  int degree() const { return m_degree; }
  int leaf_cells() const { return m_leaf_cells; }
  int lod_leaf_cells() const { return m_lod_leaf_cells; }
  int threads() {
    nb::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(m_mutex);
    return pool(m_threads).threads();
  }

  // Builds the octree of `degree` unless cached; returns its figures.
  nb::dict build(std::optional<int> degree_arg) {
    const int degree = degree_arg.value_or(m_degree);
    require_degree(degree);
    bool built_now = false;
    {
      nb::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(m_mutex);
      tree(degree, built_now);
    }
    nb::dict stats;
    add_scene_stats(stats, degree, built_now);
    return stats;
  }

  nb::tuple render(nb::handle eye, nb::handle target, nb::handle up, double fov_y, int width,
                   int height, double iso, const std::string& rootfinder,
                   const std::string& composition, const std::string& method_name,
                   std::optional<int> degree_arg, std::optional<int> iterations_arg,
                   std::optional<double> tolerance_arg, std::optional<double> step_arg,
                   std::optional<int> bisections_arg, std::optional<int> threads_arg,
                   std::optional<double> lod, const std::string& backend_name, nb::handle before_work) {
    // Validate everything before any work, then let the caller look before it starts (waveiso's
    // check of the frame against the available memory: after the arguments, whose errors are
    // the ones to hear of first).
    const Camera camera{parse_vec3(eye, "eye", "(x, y, z)"), parse_vec3(target, "target", "(x, y, z)"),
                        parse_vec3(up, "up", "(x, y, z)"), fov_y, width, height};
    require_camera(camera);
    if (std::isnan(iso)) throw_value_error("iso: expected a number, got nan");
    // Beyond float range the isovalue is outside every volume's (finite float32) range anyway.
    const float iso_f = float(std::clamp(iso, -double(FLT_MAX), double(FLT_MAX)));
    const int degree = degree_arg.value_or(m_degree);
    require_degree(degree);
    RenderSettings settings;
    settings.composition = parse_composition(composition);
    settings.root_finder = parse_root_finder(rootfinder);
    settings.method = parse_name(kMethods, "method", method_name);
    settings.roots = make_root_options<float>(iterations_arg.value_or(settings.roots.iterations),
                                              tolerance_arg.value_or(settings.roots.tolerance));
    const double step = step_arg.value_or(settings.sampling_step);
    if (!(std::isfinite(step) && step >= kMinSamplingStep))
      throw_value_error("sampling_step: expected a finite step >= ", kMinSamplingStep,
                        " voxels, got ", step);
    const double samples = diagonal_in_voxels(*m_volume) / step; // the sampling method's only
    if (settings.method == Method::kSampling && samples > kMaxSamplesPerRay)
      throw_value_error("sampling_step: ", step, " voxels would take up to ", std::round(samples),
                        " samples per ray across this volume (at most ", kMaxSamplesPerRay,
                        ")");
    settings.sampling_step = float(step);
    settings.sampling_bisections = bisections_arg.value_or(settings.sampling_bisections);
    if (settings.sampling_bisections < 0 || settings.sampling_bisections > kMaxBisections)
      throw_value_error("bisections: expected 0..", kMaxBisections, ", got ",
                        settings.sampling_bisections);
    const int threads = threads_arg.value_or(m_threads);
    require_threads(threads);
    const Backend backend = parse_name(kBackends, "backend", backend_name);
    if (backend == Backend::kCuda && threads_arg)
      throw_value_error("threads: the cuda backend has no thread count, got ", *threads_arg);
    if (lod) {
      if (!(std::isfinite(*lod) && *lod >= 0.0))
        throw_value_error("lod: expected a finite threshold ε >= 0 (0: full resolution), got ", *lod);
      if (m_levels == 0) {
        const int n[3] = {m_volume->size(0), m_volume->size(1), m_volume->size(2)};
        const std::string size = concat(n[0], "x", n[1], "x", n[2]);
        const int most = WaveletHierarchy::max_levels(n);
        if (most == 0)
          throw_value_error("lod: a ", size, " volume is too small for a wavelet hierarchy (it needs ",
                            "3 samples along an axis); render it with lod=None");
        throw_value_error("lod: this renderer has no wavelet levels (",
                          m_levels_given ? "levels=0" : concat("by default a ", size, " volume gets none"),
                          "); create it with levels=1..", most, " or render with lod=None");
      }
    }

    if (!before_work.is_none()) before_work();
    auto frame = std::make_unique<Frame>();
    bool built_now = false, uploaded_now = false, hierarchy_built = false;
    int threads_used = 0;
    CudaTimings cuda_times;
    CudaLodTimings lod_times;
    LodStats lod_stats;
    {
      nb::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(m_mutex);
      if (lod) {
        CpuRenderer& cpu = pool(threads);
        threads_used = cpu.threads();
        LodReconstruction& rec = reconstruction(degree, hierarchy_built);
        if (backend == Backend::kCuda) { // the gathers and the frame on the device, the plan here
          CudaChunkReconstructor& dev = cuda_reconstructor(degree);
          lod_stats = rec.update(camera.eye, iso_f, float(*lod), cpu.pool(), &dev);
          lod_times = dev.timings();
          *frame = m_cuda.render(rec, dev, camera, iso_f, settings, &cuda_times);
        } else {
          lod_stats = rec.update(camera.eye, iso_f, float(*lod), cpu.pool());
          *frame = cpu.render(rec, camera, iso_f, settings);
        }
      } else if (backend == Backend::kCuda) {
        const Octree& octree = tree(degree, built_now);
        const CudaScene& scene = cuda_scene(degree, octree, uploaded_now);
        *frame = m_cuda.render(scene, camera, iso_f, settings, &cuda_times);
      } else {
        const Octree& octree = tree(degree, built_now);
        CpuRenderer& cpu = pool(threads);
        threads_used = cpu.threads();
        *frame = cpu.render(*m_volume, octree, camera, iso_f, settings);
      }
    }

    nb::dict stats;
    stats["backend"] = std::string(name_of(kBackends, backend));
    if (backend == Backend::kCuda) {
      stats["device"] = cuda_status().device;
      stats["kernel_ms"] = cuda_times.kernel_ms;
      stats["download_ms"] = cuda_times.download_ms;
      if (lod) {
        stats["reconstruct_kernel_ms"] = lod_times.kernel_ms;
        stats["reconstruct_transfer_ms"] = lod_times.transfer_ms;
        stats["device_scene_bytes"] = m_cuda_lods[degree]->device_bytes();
      } else {
        const CudaScene& scene = *m_cuda_scenes[degree];
        stats["scene_uploaded"] = uploaded_now;
        stats["upload_ms"] = scene.upload_ms();
        stats["device_scene_bytes"] = scene.bytes();
      }
    }
    stats["render_ms"] = frame->render_ms;
    stats["rays"] = frame->rays;
    stats["hits"] = frame->hits;
    stats["mrays_per_s"] = frame->render_ms > 0 ? double(frame->rays) / frame->render_ms / 1e3 : 0.0;
    stats["threads"] = threads_used;
    if (backend == Backend::kCpu) stats["cpu_isa"] = std::string(frame->cpu_isa);
    stats["width"] = width;
    stats["height"] = height;
    stats["iso"] = double(iso_f);
    stats["degree"] = degree;
    stats["method"] = std::string(name_of(kMethods, settings.method));
    stats["composition"] = std::string(name_of(kCompositions, settings.composition));
    stats["rootfinder"] = std::string(name_of(kRootFinders, settings.root_finder));
    stats["iterations"] = settings.roots.iterations;
    stats["tolerance"] = double(settings.roots.tolerance);
    stats["sampling_step"] = double(settings.sampling_step);
    stats["bisections"] = settings.sampling_bisections;
    stats["levels"] = m_levels;
    if (lod) {
      add_lod_stats(stats, degree, *lod, lod_stats, hierarchy_built);
    } else {
      stats["lod"] = nb::none();
      add_scene_stats(stats, degree, built_now);
    }

    // Hand the buffers to numpy: one owner for all four arrays.
    const size_t h = size_t(height), w = size_t(width);
    Frame* owned = frame.release();
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<Frame*>(p); });
    OutputArray<float> depth(owned->depth.data(), {h, w}, owner);
    OutputArray<float> normal(owned->normal.data(), {h, w, 3}, owner);
    OutputArray<std::uint8_t> image(owned->rgba.data(), {h, w, 4}, owner);
    OutputArray<std::uint8_t> level(owned->level.data(), {h, w}, owner);
    return nb::make_tuple(depth, normal, image, level, stats);
  }

 private:
  // Both with m_mutex held.
  const Octree& tree(int degree, bool& built_now) {
    std::optional<Octree>& slot = m_trees[degree];
    if (!slot) {
      const auto start = std::chrono::steady_clock::now();
      slot = Octree::build(m_volume->grid(), degree, m_leaf_cells);
      const std::chrono::duration<double, std::milli> elapsed = std::chrono::steady_clock::now() - start;
      m_tree_ms[degree] = elapsed.count();
      built_now = true;
    }
    return *slot;
  }
  LodReconstruction& reconstruction(int degree, bool& built_now) {
    std::optional<WaveletHierarchy>& slot = m_hierarchies[degree];
    if (!slot) {
      slot = WaveletHierarchy::build(*m_volume, degree, m_levels);
      m_lods[degree] = std::make_unique<LodReconstruction>(*slot, *m_volume, m_lod_leaf_cells);
      built_now = true;
    }
    return *m_lods[degree];
  }
  // The scene of `degree` on the device, uploaded unless cached.
  const CudaScene& cuda_scene(int degree, const Octree& octree, bool& uploaded_now) {
    std::optional<CudaScene>& slot = m_cuda_scenes[degree];
    if (!slot) {
      slot.emplace(m_cuda.upload(*m_volume, octree));
      uploaded_now = true;
    }
    return *slot;
  }
  // The wavelet reconstruction kernels for `degree`'s hierarchy (built), created unless cached.
  CudaChunkReconstructor& cuda_reconstructor(int degree) {
    std::unique_ptr<CudaChunkReconstructor>& slot = m_cuda_lods[degree];
    if (!slot) slot = std::make_unique<CudaChunkReconstructor>(*m_hierarchies[degree]);
    return *slot;
  }
  CpuRenderer& pool(int threads) {
    if (!m_cpu || m_cpu_threads != threads) {
      m_cpu = std::make_unique<CpuRenderer>(threads);
      m_cpu_threads = threads;
    }
    return *m_cpu;
  }

  // Scene figures of `degree` (its octree is built). Memory per voxel counts the coefficient grid
  // and this degree's octree: what a render of that degree reads.
  void add_scene_stats(nb::dict& stats, int degree, bool built_now) {
    const Volume& v = *m_volume;
    const double voxels = double(v.size(0)) * v.size(1) * v.size(2);
    const size_t tree_bytes = m_trees[degree]->memory_bytes();
    stats["leaf_cells"] = m_leaf_cells;
    stats["volume_build_ms"] = m_volume_build_ms;
    stats["octree_build_ms"] = m_tree_ms[degree];
    stats["octree_built"] = built_now;
    stats["volume_bytes"] = v.memory_bytes();
    stats["octree_bytes"] = tree_bytes;
    stats["scene_bytes"] = v.memory_bytes() + tree_bytes;
    stats["bytes_per_voxel"] = double(v.memory_bytes() + tree_bytes) / voxels;
  }

  // Figures of a multiresolution frame: reconstruction, active chunks, the hierarchy's memory.
  void add_lod_stats(nb::dict& stats, int degree, double lod, const LodStats& s, bool built_now) {
    const Volume& v = *m_volume;
    const double voxels = double(v.size(0)) * v.size(1) * v.size(2);
    const WaveletHierarchy& h = *m_hierarchies[degree];
    const size_t work_bytes = m_lods[degree]->memory_bytes();
    stats["lod"] = lod;
    stats["reconstruct_ms"] = s.reconstruct_ms;
    stats["chunks_total"] = s.chunks_total;
    stats["chunks_active"] = s.chunks_active;
    stats["active_fraction"] = s.chunks_total > 0 ? double(s.chunks_active) / double(s.chunks_total) : 0.0;
    stats["chunks_reconstructed"] = s.chunks_reconstructed;
    stats["chunks_valid"] = s.chunks_valid;
    stats["chunk"] = h.chunk();
    stats["leaf_cells"] = m_lod_leaf_cells;
    stats["volume_build_ms"] = m_volume_build_ms;
    stats["hierarchy_build_ms"] = h.build_ms();
    stats["hierarchy_built"] = built_now;
    stats["hierarchy_bytes"] = h.memory_bytes();
    stats["reconstruction_bytes"] = work_bytes;
    stats["volume_bytes"] = v.memory_bytes();
    stats["scene_bytes"] = h.memory_bytes() + work_bytes;
    stats["bytes_per_voxel"] = double(h.memory_bytes() + work_bytes) / voxels;
  }

  std::shared_ptr<const Volume> m_volume;
  double m_volume_build_ms;
  int m_degree, m_leaf_cells, m_lod_leaf_cells, m_threads, m_levels = 0;
  bool m_levels_given = false;  // levels= was passed (not the default for the volume's size)
  std::mutex m_mutex; // guards everything below
  std::optional<Octree> m_trees[4];
  double m_tree_ms[4] = {0, 0, 0, 0};
  std::optional<WaveletHierarchy> m_hierarchies[4];
  std::unique_ptr<LodReconstruction> m_lods[4];
  std::unique_ptr<CpuRenderer> m_cpu;
  int m_cpu_threads = -1;
  CudaRenderer m_cuda; // touches no device until its first render
  std::optional<CudaScene> m_cuda_scenes[4];
  std::unique_ptr<CudaChunkReconstructor> m_cuda_lods[4]; // after m_hierarchies: destroyed first
};

std::optional<std::string> camera_problem_py(nb::handle eye, nb::handle target, nb::handle up,
                                             double fov_y, int width, int height) {
  const Camera camera{parse_vec3(eye, "eye", "(x, y, z)"), parse_vec3(target, "target", "(x, y, z)"),
                      parse_vec3(up, "up", "(x, y, z)"), fov_y, width, height};
  return camera_problem_message(camera);
}

nb::dict cuda_status_py() {
  const CudaStatus& s = cuda_status();
  nb::dict d;
  d["compiled"] = s.compiled;
  d["available"] = s.available;
  d["reason"] = s.reason;
  d["device"] = s.device;
  nb::list compositions; // those with CUDA kernels in this build
  for (const auto& [name, value] : kCompositions)
    if (s.compiled && (s.all_compositions || value == Composition::kSB2)) compositions.append(nb::str(name.data(), name.size()));
  d["compositions"] = nb::tuple(compositions);
  nb::list finders; // the root finders of the CUDA surface kernels in this build
  for (const auto& [name, value] : kRootFinders)
    if (s.compiled && (s.all_surface_finders || value == RootFinder::kLR81)) finders.append(nb::str(name.data(), name.size()));
  d["surface_rootfinders"] = nb::tuple(finders);
  return d;
}

nb::dict render_defaults() {
  const RenderSettings s;
  nb::dict d;
  d["iterations"] = s.roots.iterations;
  d["tolerance"] = double(s.roots.tolerance);
  d["sampling_step"] = double(s.sampling_step);
  d["bisections"] = s.sampling_bisections;
  d["leaf_cells"] = kDefaultLeafCells;
  d["lod_leaf_cells"] = LodReconstruction::kDefaultLeafCells;
  d["chunk"] = WaveletHierarchy::kDefaultChunk;
  // The viewer's LOD slider range: beyond ε ≈ 1/16 even level-4 nodes (16 voxels across) rarely
  // look larger than a sixteenth of their distance, so the frame is the coarsest level.
  d["lod_max"] = 0.0625;
  return d;
}

} // namespace

void bind_render(nb::module_& m) {
  m.attr("METHODS") = nb::make_tuple("exact", "sampling");
  m.attr("MAX_IMAGE_SIDE") = kMaxImageSide;
  m.attr("NO_LEVEL") = int(kNoLevel);
  m.def("cuda_status", &cuda_status_py,
        "Whether this build has the CUDA backend ('compiled') and this machine can run it "
        "('available'); 'reason' says why not, 'device' names the GPU, 'compositions' those with "
        "CUDA kernels in this build, 'surface_rootfinders' the root finders of its surface kernels. Probed once, on first call.");
  m.def("render_defaults", &render_defaults,
        "Default iterations, tolerance, sampling_step, bisections, leaf_cells (plain frames) and "
        "lod_leaf_cells (lod frames) of a render.");
  m.def("camera_problem", &camera_problem_py, nb::arg("eye"), nb::arg("target"), nb::arg("up"),
        nb::arg("fov_y"), nb::arg("width"), nb::arg("height"),
        nb::sig("def camera_problem(eye: typing.Sequence[float], target: typing.Sequence[float], "
                "up: typing.Sequence[float], fov_y: float, width: int, height: int) -> str | None"),
        "Why this pinhole camera (DESIGN §1) cannot be rendered, or None when it can. "
        "TypeError/ValueError for vectors that are not 3 finite numbers.");

  nb::class_<RendererObject>(m, "Renderer", R"doc(The renderers of one volume (use waveiso.Renderer).

Renderer(volume, degree=3, threads=0, leaf_cells=2, lod_leaf_cells=4, levels=None): octrees and wavelet
hierarchies are built per degree on first use and cached; threads=0 uses every core; levels=None
picks the wavelet levels that leave about one chunk at the coarsest level.)doc")
      .def(nb::init<const VolumeObject&, int, int, int, int, std::optional<int>>(), nb::arg("volume"),
           nb::arg("degree") = 3, nb::arg("threads") = 0, nb::arg("leaf_cells") = kDefaultLeafCells,
           nb::arg("lod_leaf_cells") = LodReconstruction::kDefaultLeafCells, nb::arg("levels") = nb::none())
      .def_prop_ro("degree", &RendererObject::degree)
      .def_prop_ro("levels", &RendererObject::levels)
      .def_prop_ro("leaf_cells", &RendererObject::leaf_cells)
      .def_prop_ro("lod_leaf_cells", &RendererObject::lod_leaf_cells)
      .def_prop_ro("threads", &RendererObject::threads, "Threads of the current pool (caller included).")
      .def("build", &RendererObject::build, nb::arg("degree") = nb::none(),
           "Build (or find cached) the octree of `degree` (default: the renderer's); returns the "
           "scene figures: octree_build_ms, octree_bytes, bytes_per_voxel, ...")
      .def("render", &RendererObject::render, nb::arg("eye"), nb::arg("target"), nb::arg("up"),
           nb::arg("fov_y"), nb::arg("width"), nb::arg("height"), nb::arg("iso"),
           nb::arg("rootfinder") = "lr81", nb::arg("composition") = "sb2",
           nb::arg("method") = "exact", nb::arg("degree") = nb::none(),
           nb::arg("iterations") = nb::none(), nb::arg("tolerance") = nb::none(),
           nb::arg("sampling_step") = nb::none(), nb::arg("bisections") = nb::none(),
           nb::arg("threads") = nb::none(), nb::arg("lod") = nb::none(), nb::arg("backend") = "cpu",
           nb::arg("before_work") = nb::none(),
           nb::sig("def render(self, eye: typing.Sequence[float], target: typing.Sequence[float], "
                   "up: typing.Sequence[float], fov_y: float, width: int, height: int, iso: float, "
                   "rootfinder: str = 'lr81', composition: str = 'sb2', method: str = 'exact', "
                   "degree: int | None = None, iterations: int | None = None, "
                   "tolerance: float | None = None, sampling_step: float | None = None, "
                   "bisections: int | None = None, threads: int | None = None, "
                   "lod: float | None = None, backend: str = 'cpu', "
                   "before_work: typing.Callable[[], None] | None = None) "
                   "-> tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.float32], "
                   "numpy.typing.NDArray[numpy.uint8], numpy.typing.NDArray[numpy.uint8], "
                   "dict[str, typing.Any]]"),
           "Render one frame: (depth (H, W) float32, normal (H, W, 3) float32, image (H, W, 4) "
           "uint8, level (H, W) uint8, stats dict). Arguments as for waveiso.Renderer.render; "
           "before_work() is called once the arguments are valid, before the frame is made.");
}

} // namespace waveiso::python
