// Host-side helpers of the CUDA backend's .cu files: wall-clock milliseconds, and the check that
// a device can run before any CUDA call.
#pragma once

#include <chrono>

#include "cuda_backend.h"

namespace waveiso::cuda {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// BackendUnavailable (saying why) unless cuda_status() found a usable device.
inline void require_device() {
  const CudaStatus& s = cuda_status();
  if (!s.available) throw BackendUnavailable("CUDA backend not available: " + s.reason);
}

} // namespace waveiso::cuda
