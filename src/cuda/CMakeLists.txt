# waveiso_cuda: the CUDA backend (cuda_backend.h), plain C++ to its users. With CUDA, the render
# kernels (one translation unit per degree, so they compile in parallel), the renderer and the
# device probe; without, cuda_unavailable.cpp, which says why for every call.
if(NOT WAVEISO_HAS_CUDA)
  add_library(waveiso_cuda STATIC cuda_unavailable.cpp)
  target_link_libraries(waveiso_cuda PUBLIC waveiso_cpu PRIVATE waveiso_warnings)
  set_target_properties(waveiso_cuda PROPERTIES POSITION_INDEPENDENT_CODE ON)
  return()
endif()

# Which kernels: all (dev builds), or "default" (the Python extension's build under pip): the
# volume kernels of SB2 alone and the surface kernels of LR81 alone, a quarter of each, so a
# quarter of the CUDA compile time.
if(SKBUILD)
  set(_waveiso_kernels default)
else()
  set(_waveiso_kernels all)
endif()
set(WAVEISO_CUDA_KERNELS ${_waveiso_kernels} CACHE STRING
    "CUDA render kernels: all, or default (volumes: SB2; surfaces: LR81)")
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

# The surface kernels (cuda_surface.h), one translation unit per root finder: LR81's always,
# the other three with "all". Sturm's spill from degree 10 on (the Sturm sequence in double of a
# degree-d polynomial, (d+1)(d+2)/2 coefficients, run-time indexed, beside the composition):
# built like waveiso_cuda_sturm3, with spills reported as warnings; every other surface kernel
# builds with spills as errors. bench/cuda/surface_resources.py reports registers, stack and
# spills per kernel.
set(_waveiso_surface_kernels surface_lr81.cu)
if(_waveiso_all)
  list(APPEND _waveiso_surface_kernels surface_mr07.cu surface_rf.cu)
  add_library(waveiso_cuda_surface_sturm OBJECT surface_sturm.cu)
  target_link_libraries(waveiso_cuda_surface_sturm PRIVATE waveiso_cpu)
  target_compile_options(waveiso_cuda_surface_sturm PRIVATE
    --expt-relaxed-constexpr -Xptxas=-warn-spills
    -Werror=cross-execution-space-call,reorder,deprecated-declarations)
  set_target_properties(waveiso_cuda_surface_sturm PROPERTIES POSITION_INDEPENDENT_CODE ON)
  list(APPEND _waveiso_surface_kernels $<TARGET_OBJECTS:waveiso_cuda_surface_sturm>)
endif()

add_library(waveiso_cuda STATIC
  cuda_status.cu
  cuda_renderer.cu
  cuda_lod.cu
  cuda_surface.cu
  cull_kernel.cu
  render_d1.cu
  render_d2.cu
  render_d3.cu
  $<TARGET_OBJECTS:waveiso_cuda_sturm3>
  ${_waveiso_surface_kernels})
target_link_libraries(waveiso_cuda PUBLIC waveiso_cpu CUDA::cudart_static PRIVATE waveiso_cuda_flags)
string(REPLACE ";" "," _waveiso_archs "${CMAKE_CUDA_ARCHITECTURES}")
target_compile_definitions(waveiso_cuda PRIVATE WAVEISO_CUDA_ARCHITECTURES="${_waveiso_archs}"
                           WAVEISO_CUDA_ALL_COMPOSITIONS=${_waveiso_all}
                           WAVEISO_CUDA_ALL_SURFACE_FINDERS=${_waveiso_all})
set_target_properties(waveiso_cuda waveiso_cuda_sturm3 PROPERTIES POSITION_INDEPENDENT_CODE ON)

