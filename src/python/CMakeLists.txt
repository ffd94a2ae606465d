# The nanobind extension waveiso._core (built by `pip install .` through scikit-build-core).
#
# Layout of the installed package: python/waveiso/*.py are copied by scikit-build-core
# (tool.scikit-build.wheel.packages); this file adds the compiled module, its generated stub and
# the PEP 561 marker next to them.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# NOMINSIZE: nanobind optimises extensions for size (-Os) by default, which would slow down the
# composition and root-finding loops that solve_cells times; keep the project's -O3.
# NB_SUPPRESS_WARNINGS: nanobind's headers are system headers to waveiso_warnings.
nanobind_add_module(_core NB_STATIC NOMINSIZE NB_SUPPRESS_WARNINGS
  module.cpp
  array_args.cpp
  names.cpp
  bind_field.cpp
  bind_compose.cpp
  bind_roots.cpp
  bind_solve.cpp
  bind_volume.cpp
  bind_render.cpp
  bind_surface.cpp
  scene_args.cpp
  cell_inputs.cpp)
# waveiso_cpu: the Volume, the octree and the CPU renderer (static, position-independent);
# waveiso_cuda: the CUDA renderer with the CUDA runtime linked statically (import needs no driver),
# or, in a build without CUDA, its stand-in that reports "not compiled in".
target_link_libraries(_core PRIVATE waveiso_cpu waveiso_cuda waveiso::core waveiso_warnings)
target_compile_definitions(_core PRIVATE WAVEISO_VERSION="${PROJECT_VERSION}")

# Stub generated from the compiled module (signatures and docstrings), so it cannot drift.
nanobind_add_stub(_core_stub
  MODULE _core
  OUTPUT _core.pyi
  MARKER_FILE py.typed
  PYTHON_PATH $<TARGET_FILE_DIR:_core>
  DEPENDS _core)

install(TARGETS _core LIBRARY DESTINATION waveiso)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_core.pyi ${CMAKE_CURRENT_BINARY_DIR}/py.typed
        DESTINATION waveiso)
