// waveiso._core: the compiled part of the waveiso package (nanobind).
//
// Import waveiso rather than this module. Degrees, methods and precisions are chosen by name at
// run time and dispatched once per call into fully unrolled template instantiations.
#include <string>

#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "bindings.h"
#include "names.h"
#include "thread_count.h"

namespace nb = nanobind;

namespace {

// Tuple of the canonical names, in the order of the paper's tables.
template <class Table>
nb::tuple names_of(const Table& table) {
  nb::list names;
  for (const auto& entry : table) names.append(nb::str(entry.first.data(), entry.first.size()));
  return nb::tuple(names);
}

nb::dict build_info() {
  nb::dict info;
  info["version"] = WAVEISO_VERSION;
#if defined(__clang__)
  info["compiler"] = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  info["compiler"] = std::string("gcc ") + __VERSION__;
#else
  info["compiler"] = "unknown";
#endif
#if defined(NDEBUG)
  info["assertions"] = false;
#else
  info["assertions"] = true;
#endif
  info["cxx_standard"] = static_cast<long>(__cplusplus);
  return info;
}

} // namespace

NB_MODULE(_core, m) {
  using namespace waveiso;
  m.doc() = "waveiso core: B-spline cells, composition along rays, first-root finders, and the "
            "CPU isosurface renderer.";
  m.attr("__version__") = WAVEISO_VERSION;
  m.attr("DEGREES") = nb::make_tuple(1, 2, 3);
  m.attr("COMPOSITIONS") = names_of(python::kCompositions);
  m.attr("ROOT_FINDERS") = names_of(python::kRootFinders);
  m.attr("MISS") = static_cast<int>(RootStatus::kMiss);
  m.attr("HIT") = static_cast<int>(RootStatus::kHit);
  m.attr("INVALID") = static_cast<int>(RootStatus::kInvalid);
  m.attr("MAX_ITERATIONS") = RootOptions<double>::kMaxIterations;
  m.attr("MAX_THREADS") = python::kMaxThreads;
  m.def("build_info", &build_info,
        "Compiler, language standard and assertion setting the extension was built with.");
  python::bind_field(m);
  python::bind_compose(m);
  python::bind_roots(m);
  python::bind_solve(m);
  python::bind_volume(m);
  python::bind_render(m);
  python::bind_surface(m);
}
