# waveiso: wavelet-based multiresolution isosurface rendering (Steinberger & Grabner).
#
# Targets
#   waveiso::core      header-only core (include/waveiso): polynomials, composition, roots,
#                      octree traversal, per-ray first hit
#   waveiso_cpu        the CPU backend: volume, octree build, tile renderer (src/core, src/cpu)
#   tests/             GoogleTest suites (ctest)            WAVEISO_BUILD_TESTS
#   bench/             Tables 1-3 benchmarks (CPU)           WAVEISO_BUILD_BENCH
#   bench/cuda/        Table 3 on the GPU                    WAVEISO_BUILD_CUDA_BENCH (with CUDA)
#   src/python/        the nanobind extension waveiso._core WAVEISO_BUILD_PYTHON (on under pip)
#   waveiso_cuda       the CUDA backend (src/cuda), compiled when nvcc is found (WAVEISO_CUDA=AUTO|ON|OFF);
#                      without CUDA, the same interface reporting "not compiled in"
cmake_minimum_required(VERSION 3.24)
project(waveiso VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Under pip (scikit-build-core sets SKBUILD, to "2", which option() would read as OFF) only the
# Python extension is built; a plain CMake build is a developer's: tests and benchmarks.
if(SKBUILD)
  set(_waveiso_dev OFF)
  set(_waveiso_pip ON)
else()
  set(_waveiso_dev ON)
  set(_waveiso_pip OFF)
endif()
option(WAVEISO_BUILD_TESTS "Build the C++ tests" ${_waveiso_dev})
option(WAVEISO_BUILD_BENCH "Build the benchmarks" ${_waveiso_dev})
option(WAVEISO_BUILD_PYTHON "Build the Python extension" ${_waveiso_pip})
# The GPU benchmark alone (bench/cuda) needs neither zlib nor GMP: scripts/gpu-check builds it
# without the CPU benchmarks.
option(WAVEISO_BUILD_CUDA_BENCH "Build the GPU benchmark (with CUDA)" ${WAVEISO_BUILD_BENCH})
# The CPU renderer's AVX2 twins (src/cpu/cpu_isa.h) give the same frames as the baseline code,
# faster, and take most of the CPU library's compile time: scripts/gpu-check, whose CPU frames
# are only references, builds without them.
option(WAVEISO_CPU_AVX2_TWINS "Compile AVX2 twins of the CPU renderer's default loops (x86-64, GCC or Clang)" ON)
set(WAVEISO_CUDA AUTO CACHE STRING "Build the CUDA sources: AUTO (if nvcc is found), ON or OFF")
set_property(CACHE WAVEISO_CUDA PROPERTY STRINGS AUTO ON OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(waveiso_ccache)
include(waveiso_warnings)
include(waveiso_sanitizers)
include(waveiso_cuda)

add_library(waveiso_core INTERFACE)
add_library(waveiso::core ALIAS waveiso_core)
target_include_directories(waveiso_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(waveiso_core INTERFACE cxx_std_20)
# Every product and sum rounded on its own, never fused into a multiply-add: the CPU renderer's
# memo paths (the cell cache and its vector composition, block culling) are bitwise the plain
# path only if the same expression rounds the same wherever it is inlined, and GCC fuses by
# default wherever the target has FMA (-march=native, aarch64), differently per context. The
# portable x86-64 build has no FMA, so its code is the same either way. (CUDA keeps nvcc's
# fusion: GPU frames agree with CPU frames within the hits' error bounds, not bitwise.)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(waveiso_core INTERFACE "$<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>")
endif()

add_subdirectory(src/cpu)
add_subdirectory(src/cuda) # the CUDA backend, or its "not compiled in" stand-in

if(WAVEISO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WAVEISO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(WAVEISO_HAS_CUDA AND WAVEISO_BUILD_CUDA_BENCH)
  add_subdirectory(bench/cuda)
endif()
if(WAVEISO_BUILD_PYTHON)
  add_subdirectory(src/python)
endif()
