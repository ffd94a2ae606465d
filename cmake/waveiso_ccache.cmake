# Compiles through ccache where it is installed (WAVEISO_CCACHE, on by default). scripts/test
# builds the CPU sources twice with the same flags, in the dev preset and in pip's build of the
# extension, and the second build takes them from the cache. A launcher set by the user (the
# cache variables or the environment variables of the same names) wins.
option(WAVEISO_CCACHE "Compile through ccache when it is found" ON)
if(WAVEISO_CCACHE)
  find_program(WAVEISO_CCACHE_PROGRAM ccache)
  if(WAVEISO_CCACHE_PROGRAM)
    foreach(lang CXX CUDA)
      if(NOT DEFINED CMAKE_${lang}_COMPILER_LAUNCHER AND NOT DEFINED ENV{CMAKE_${lang}_COMPILER_LAUNCHER})
        set(CMAKE_${lang}_COMPILER_LAUNCHER "${WAVEISO_CCACHE_PROGRAM}")
      endif()
    endforeach()
  endif()
endif()
