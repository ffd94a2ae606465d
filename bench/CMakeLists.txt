# Benchmarks reproducing the paper's Table 1 (composition) and Table 2 (root finding), the
# unrolling factor of §3.6 and Table 3 (rendering), on the CPU. They print Markdown tables and
# write JSON records to bench/results/ (git-ignored; BENCHMARKS.md carries the tables).
# Registers and machine-code operation counts of the same methods under CUDA come from
# machine_code.py (no GPU needed); bench/cuda/ has the GPU benchmarks.
#
# WAVEISO_BENCH_NATIVE=ON also builds <name>_native with -march=native, to be reported as such;
# the default build is portable (-O3 from the Release flags only).

option(WAVEISO_BENCH_NATIVE "Also build the benchmarks with -march=native" OFF)

# The exact reference uses GMP's C++ rationals; without them it falls back to long double.
find_path(WAVEISO_GMPXX_INCLUDE_DIR gmpxx.h)
find_library(WAVEISO_GMPXX_LIBRARY gmpxx)
find_library(WAVEISO_GMP_LIBRARY gmp)
if(WAVEISO_GMPXX_INCLUDE_DIR AND WAVEISO_GMPXX_LIBRARY AND WAVEISO_GMP_LIBRARY)
  set(_waveiso_gmp ON)
else()
  set(_waveiso_gmp OFF)
endif()
message(STATUS "waveiso: benchmark reference in exact rationals (GMP): ${_waveiso_gmp}")

string(TOUPPER "${CMAKE_BUILD_TYPE}" _waveiso_cfg)
set(_waveiso_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_waveiso_cfg}}")
string(STRIP "${_waveiso_flags}" _waveiso_flags)

# waveiso_add_bench(<name> [TIMED <src>...] [UNTIMED <src>...]): the executable <name> from
# <name>.cpp and the given sources. UNTIMED sources only count operations or compute references,
# so they are built with -O1: their fully unrolled exact-arithmetic code is slow to optimise and
# gains nothing from it.
function(waveiso_add_bench name)
  cmake_parse_arguments(ARG "" "" "TIMED;UNTIMED" ${ARGN})
  if(ARG_UNTIMED)
    set_source_files_properties(${ARG_UNTIMED} PROPERTIES COMPILE_OPTIONS -O1)
  endif()
  set(_variants "${name}|")
  if(WAVEISO_BENCH_NATIVE)
    list(APPEND _variants "${name}_native|-march=native")
  endif()
  foreach(_variant IN LISTS _variants)
    string(REPLACE "|" ";" _parts "${_variant}")
    list(GET _parts 0 _target)
    list(LENGTH _parts _n)
    set(_extra "")
    if(_n GREATER 1)
      list(GET _parts 1 _extra)
    endif()
    add_executable(${_target} ${name}.cpp ${ARG_TIMED} ${ARG_UNTIMED})
    target_link_libraries(${_target} PRIVATE waveiso::core waveiso_warnings)
    target_compile_options(${_target} PRIVATE ${_extra})
    string(STRIP "${_waveiso_flags} ${_extra}" _all_flags)
    target_compile_definitions(${_target} PRIVATE
      WAVEISO_BENCH_CXX_FLAGS="${_all_flags}"
      WAVEISO_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
      WAVEISO_BENCH_RESULTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/results")
    if(_waveiso_gmp)
      target_include_directories(${_target} PRIVATE ${WAVEISO_GMPXX_INCLUDE_DIR})
      target_link_libraries(${_target} PRIVATE ${WAVEISO_GMPXX_LIBRARY} ${WAVEISO_GMP_LIBRARY})
      target_compile_definitions(${_target} PRIVATE WAVEISO_BENCH_HAS_GMP=1)
    endif()
  endforeach()
endfunction()

waveiso_add_bench(compose_bench TIMED compose_timing.cpp UNTIMED compose_ops.cpp compose_accuracy.cpp)
waveiso_add_bench(roots_bench)
waveiso_add_bench(unroll_bench)

# Would SIMD ray packets pay? The core's composition on an 8-lane vector type vs scalar.
waveiso_add_bench(simd_bench)

# Table 3: the CPU renderer on the shared volumes (gzip-compressed ones read through zlib).
find_package(ZLIB REQUIRED)
waveiso_add_bench(render_bench)
# Table 4: view-dependent wavelet reconstruction on the same volumes.
waveiso_add_bench(lod_bench)
foreach(_t render_bench render_bench_native lod_bench lod_bench_native)
  if(TARGET ${_t})
    target_link_libraries(${_t} PRIVATE waveiso_cpu ZLIB::ZLIB)
  endif()
endforeach()

# Figure 4: single algebraic surfaces, our method against the frustum form [RS08].
waveiso_add_bench(surface_bench)
foreach(_t surface_bench surface_bench_native)
  if(TARGET ${_t})
    target_link_libraries(${_t} PRIVATE waveiso_cpu)
  endif()
endforeach()

# The kernels that machine_code.py inspects (cuda/table_kernels.cu) are built into the GPU
# benchmark cuda_table_bench (bench/cuda/CMakeLists.txt), so every CUDA build compiles them.
