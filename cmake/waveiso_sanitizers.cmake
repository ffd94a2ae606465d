# WAVEISO_SANITIZE=ON builds everything with AddressSanitizer and UndefinedBehaviorSanitizer,
# failing at the first report (the "asan" preset; run in CI).
option(WAVEISO_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(WAVEISO_SANITIZE)
  set(_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${_san}>") # quoted: the list stays in the genex
  add_link_options(${_san})
endif()
