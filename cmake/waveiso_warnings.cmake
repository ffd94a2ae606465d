# One INTERFACE target carrying the warning set, linked by every target the project compiles.
add_library(waveiso_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_warnings -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  target_compile_options(waveiso_warnings INTERFACE "$<$<COMPILE_LANGUAGE:CXX>:${_warnings}>")
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC notes that a 32-byte vector passed by value has another ABI without AVX. The CPU
  # renderer's 8-lane values (src/cpu/ray_packet.h) pass only between inlined functions of one
  # translation unit, never across a call that two builds could disagree on.
  target_compile_options(waveiso_warnings INTERFACE "$<$<COMPILE_LANGUAGE:CXX>:-Wno-psabi>")
endif()
