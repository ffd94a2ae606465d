# The GPU benchmarks (Table 3 and Figure 4 on the GPU): plain C++ against the CUDA backend, so it needs neither
# zlib nor GMP (scripts/gpu-check builds it on a bare GPU machine). Run it only where a device is.
string(REPLACE ";" "," _waveiso_archs "${CMAKE_CUDA_ARCHITECTURES}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" _waveiso_cfg)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_waveiso_cfg}}" _waveiso_cxx_flags)
add_executable(cuda_render_bench cuda_render_bench.cpp)
target_link_libraries(cuda_render_bench PRIVATE waveiso_cuda waveiso_warnings)
target_compile_definitions(cuda_render_bench PRIVATE
  WAVEISO_BENCH_CXX_FLAGS="${_waveiso_cxx_flags}"
  WAVEISO_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  WAVEISO_BENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/bench/results"
  WAVEISO_BENCH_CUDA_COMPILER="nvcc ${CMAKE_CUDA_COMPILER_VERSION}"
  WAVEISO_BENCH_CUDA_ARCHITECTURES="${_waveiso_archs}")

# Figure 4 on the GPU: the CUDA surface renderer against the frustum form.
add_executable(cuda_surface_bench cuda_surface_bench.cpp)
target_link_libraries(cuda_surface_bench PRIVATE waveiso_cuda waveiso_warnings)
target_compile_definitions(cuda_surface_bench PRIVATE
  WAVEISO_BENCH_CXX_FLAGS="${_waveiso_cxx_flags}"
  WAVEISO_BENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/bench/results"
  WAVEISO_BENCH_CUDA_COMPILER="nvcc ${CMAKE_CUDA_COMPILER_VERSION}"
  WAVEISO_BENCH_CUDA_ARCHITECTURES="${_waveiso_archs}")

# Tables 1, 2 and §3.6 on the GPU: the kernels of table_kernels.cu (machine_code.py reads their
# machine code; this build also keeps them compiling) timed with CUDA events.
add_executable(cuda_table_bench cuda_table_bench.cu table_kernels.cu)
target_link_libraries(cuda_table_bench PRIVATE waveiso::core)
target_compile_options(cuda_table_bench PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -Werror=all-warnings>)
target_compile_definitions(cuda_table_bench PRIVATE
  WAVEISO_BENCH_CXX_FLAGS="${_waveiso_cxx_flags}"
  WAVEISO_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  WAVEISO_BENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/bench/results")

# Table 4's reconstruction on the GPU: the wavelet gather kernels against the CPU's.
add_executable(cuda_lod_bench cuda_lod_bench.cpp)
target_link_libraries(cuda_lod_bench PRIVATE waveiso_cuda waveiso_warnings)
target_compile_definitions(cuda_lod_bench PRIVATE
  WAVEISO_BENCH_CXX_FLAGS="${_waveiso_cxx_flags}"
  WAVEISO_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  WAVEISO_BENCH_RESULTS_DIR="${PROJECT_SOURCE_DIR}/bench/results"
  WAVEISO_BENCH_CUDA_COMPILER="nvcc ${CMAKE_CUDA_COMPILER_VERSION}"
  WAVEISO_BENCH_CUDA_ARCHITECTURES="${_waveiso_archs}")
