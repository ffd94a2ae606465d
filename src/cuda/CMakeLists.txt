# waveiso_cuda: the CUDA backend (cuda_backend.h), plain C++ to its users. With CUDA, the render
# kernels (one translation unit per degree, so they compile in parallel), the renderer and the
# device probe; without, cuda_unavailable.cpp, which says why for every call.
if(NOT WAVEISO_HAS_CUDA)
  add_library(waveiso_cuda STATIC cuda_unavailable.cpp)
  target_link_libraries(waveiso_cuda PUBLIC waveiso_cpu PRIVATE waveiso_warnings)
  set_target_properties(waveiso_cuda PROPERTIES POSITION_INDEPENDENT_CODE ON)
  return()
endif()

# Which compositions get kernels: all five (dev builds), or SB2 alone ("default", the Python
# extension's build under pip: a quarter of the kernels, so a quarter of the CUDA compile time).
if(SKBUILD)
  set(_waveiso_kernels default)
else()
  set(_waveiso_kernels all)
endif()
set(WAVEISO_CUDA_KERNELS ${_waveiso_kernels} CACHE STRING "CUDA render kernels: all (every composition) or default (SB2)")
set_property(CACHE WAVEISO_CUDA_KERNELS PROPERTY STRINGS all default)
if(WAVEISO_CUDA_KERNELS STREQUAL "all")
  set(_waveiso_all 1)
elseif(WAVEISO_CUDA_KERNELS STREQUAL "default")
  set(_waveiso_all 0)
else()
  message(FATAL_ERROR "WAVEISO_CUDA_KERNELS must be all or default, got '${WAVEISO_CUDA_KERNELS}'")
endif()
message(STATUS "waveiso: CUDA render kernels: ${WAVEISO_CUDA_KERNELS}")

# Sturm's kernels of degree 3 spill (render_d3_sturm.cu says why): the same flags, with spills
# reported as warnings rather than errors; every other nvcc warning stays an error.
add_library(waveiso_cuda_sturm3 OBJECT render_d3_sturm.cu)
target_link_libraries(waveiso_cuda_sturm3 PRIVATE waveiso_cpu)
target_compile_definitions(waveiso_cuda_sturm3 PRIVATE WAVEISO_CUDA_ALL_COMPOSITIONS=${_waveiso_all})
target_compile_options(waveiso_cuda_sturm3 PRIVATE
  --expt-relaxed-constexpr -Xptxas=-warn-spills
  -Werror=cross-execution-space-call,reorder,deprecated-declarations)

add_library(waveiso_cuda STATIC
  cuda_status.cu
  cuda_renderer.cu
  cuda_lod.cu
  render_d1.cu
  render_d2.cu
  render_d3.cu
  $<TARGET_OBJECTS:waveiso_cuda_sturm3>)
target_link_libraries(waveiso_cuda PUBLIC waveiso_cpu CUDA::cudart_static PRIVATE waveiso_cuda_flags)
string(REPLACE ";" "," _waveiso_archs "${CMAKE_CUDA_ARCHITECTURES}")
target_compile_definitions(waveiso_cuda PRIVATE WAVEISO_CUDA_ARCHITECTURES="${_waveiso_archs}"
                           WAVEISO_CUDA_ALL_COMPOSITIONS=${_waveiso_all})
set_target_properties(waveiso_cuda waveiso_cuda_sturm3 PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The single-surface headers (waveiso/algebraic) in device code: a compile check, until the
# surface renderer gets a CUDA backend of its own.
add_library(waveiso_cuda_surface OBJECT surface_kernels.cu)
target_link_libraries(waveiso_cuda_surface PRIVATE waveiso::core waveiso_cuda_flags)

