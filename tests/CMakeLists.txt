# C++ tests: GoogleTest, with GMP's exact rationals as the independent reference (tests/cpp), and
# the CUDA backend's tests (tests/cuda, with CUDA only). WAVEISO_BUILD_CPP_TESTS=OFF builds the
# CUDA tests alone (scripts/gpu-check: GMP need not be installed on a GPU machine).
# GoogleTest installed, or built from the source tree WAVEISO_GTEST_SOURCE names (a GPU machine
# without it: scripts/gpu-check --prepare copies /usr/src/googletest into the checkout).
set(WAVEISO_GTEST_SOURCE "" CACHE PATH "GoogleTest sources to build instead of find_package(GTest)")
if(WAVEISO_GTEST_SOURCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${WAVEISO_GTEST_SOURCE} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
else()
  find_package(GTest 1.10 REQUIRED)
endif()
include(GoogleTest)
option(WAVEISO_BUILD_CPP_TESTS "Build the tests of the core and the CPU backend (need GMP)" ON)

if(WAVEISO_BUILD_CPP_TESTS)
  find_library(GMP_LIBRARY gmp REQUIRED)
  find_library(GMPXX_LIBRARY gmpxx REQUIRED)
  find_path(GMP_INCLUDE_DIR gmpxx.h REQUIRED)

  add_executable(waveiso_tests
    cpp/test_polynomial.cpp
    cpp/test_cell.cpp
    cpp/test_compose.cpp
    cpp/test_roots.cpp
    cpp/test_render.cpp
    cpp/test_cell_cache.cpp
    cpp/test_compose_simd.cpp
    cpp/test_cpu_isa.cpp
    cpp/test_hit_gradient.cpp
    cpp/test_ray_cone.cpp
    cpp/test_leaf_list.cpp
    cpp/test_ray_packet.cpp
    cpp/test_gamma.cpp
    cpp/test_traverse.cpp
    cpp/test_octree.cpp
    cpp/test_thread_pool.cpp
    cpp/test_scene_blob.cpp
    cpp/test_hierarchy_blob.cpp
    cpp/test_wavelet.cpp
    cpp/test_gather_job.cpp
    cpp/test_algebraic.cpp)
  target_include_directories(waveiso_tests PRIVATE cpp ${GMP_INCLUDE_DIR})
  target_link_libraries(waveiso_tests PRIVATE waveiso::core waveiso_cpu waveiso_warnings GTest::gtest_main
                        ${GMPXX_LIBRARY} ${GMP_LIBRARY})
  gtest_discover_tests(waveiso_tests DISCOVERY_TIMEOUT 60)
endif()

if(WAVEISO_HAS_CUDA)
  add_subdirectory(cuda)
endif()
