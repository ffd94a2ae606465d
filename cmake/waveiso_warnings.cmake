# One INTERFACE target carrying the warning set, linked by every target the project compiles.
add_library(waveiso_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_warnings -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  target_compile_options(waveiso_warnings INTERFACE "$<$<COMPILE_LANGUAGE:CXX>:${_warnings}>")
endif()
