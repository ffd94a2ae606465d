// Thread counts as the Python API takes them (Renderer, Surface, their render calls, and the
// command line through MAX_THREADS): 0 for every core, else a count up to kMaxThreads.
#pragma once

#include "errors.h"

namespace waveiso::python {

inline constexpr int kMaxThreads = 1024;

inline void require_threads(int threads) {
  if (threads < 0 || threads > kMaxThreads)
    throw_value_error("threads: expected 0 (all cores) or a count up to ", kMaxThreads, ", got ", threads);
}

} // namespace waveiso::python
