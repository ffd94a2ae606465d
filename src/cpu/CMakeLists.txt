# The CPU backend: volume and octree building (src/core) and the tile renderer (src/cpu); single
# algebraic surfaces (src/core/surface, the surface_* and frustum_form sources).
find_package(Threads REQUIRED)
add_library(waveiso_cpu STATIC
  ../core/volume.cpp
  ../core/octree.cpp
  ../core/wavelet_transform.cpp
  ../core/wavelet_hierarchy.cpp
  lod_reconstruction.cpp
  ../core/scene_blob.cpp
  ../core/hierarchy_blob.cpp
  thread_pool.cpp
  cpu_isa.cpp
  render.cpp
  render_d1.cpp
  render_d2.cpp
  render_d3.cpp
  ../core/surface.cpp
  frustum_form.cpp
  screen_bounds.cpp
  surface_render.cpp
  surface_homogeneous.cpp
  surface_homogeneous_dynamic.cpp
  surface_tensor.cpp
  surface_frustum.cpp)
if(NOT WAVEISO_CPU_AVX2_TWINS)
  target_compile_definitions(waveiso_cpu PUBLIC WAVEISO_NO_AVX2_TWINS)
endif()
target_link_libraries(waveiso_cpu PUBLIC waveiso::core Threads::Threads PRIVATE waveiso_warnings)
set_target_properties(waveiso_cpu PROPERTIES POSITION_INDEPENDENT_CODE ON)
