# waveiso: wavelet-based multiresolution isosurface rendering (Steinberger & Grabner).
#
# Targets
#   waveiso::core      header-only core (include/waveiso): polynomials, composition, roots,
#                      octree traversal, per-ray first hit
#   waveiso_cpu        the CPU backend: volume, octree build, tile renderer (src/core, src/cpu)
#   tests/             GoogleTest suites (ctest)            WAVEISO_BUILD_TESTS
#   bench/             Table 1 / Table 2 benchmarks          WAVEISO_BUILD_BENCH
#   src/python/        the nanobind extension waveiso._core WAVEISO_BUILD_PYTHON (on under pip)
#   src/cuda/          CUDA sources, compiled when nvcc is found (WAVEISO_CUDA=AUTO|ON|OFF)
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
set(WAVEISO_CUDA AUTO CACHE STRING "Build the CUDA sources: AUTO (if nvcc is found), ON or OFF")
set_property(CACHE WAVEISO_CUDA PROPERTY STRINGS AUTO ON OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(waveiso_warnings)
include(waveiso_sanitizers)
include(waveiso_cuda)

add_library(waveiso_core INTERFACE)
add_library(waveiso::core ALIAS waveiso_core)
target_include_directories(waveiso_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(waveiso_core INTERFACE cxx_std_20)

add_subdirectory(src/cpu)

if(WAVEISO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WAVEISO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(WAVEISO_BUILD_PYTHON)
  add_subdirectory(src/python)
endif()
if(WAVEISO_HAS_CUDA)
  add_subdirectory(src/cuda)
endif()
