# The CUDA backend's tests (built with CUDA; the device tests skip at run time without a GPU).
# Plain C++ against cuda_backend.h, so they need GoogleTest and nothing else (no GMP).
add_executable(waveiso_cuda_tests test_cuda_render.cpp test_cuda_wavelet.cpp test_cuda_surface.cpp)
target_link_libraries(waveiso_cuda_tests PRIVATE waveiso_cuda waveiso_warnings GTest::gtest_main)
target_compile_definitions(waveiso_cuda_tests PRIVATE
  WAVEISO_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(waveiso_cuda_tests DISCOVERY_TIMEOUT 60)
