// cuda_status(): can this machine run the CUDA backend? The runtime is linked statically
// (cudart_static) and loads the driver (libcuda) on its first call, here; without a driver
// that call fails with an error code, so loading waveiso never depends on one.
#include <cuda_runtime.h>

#include <cstdio>
#include <string>

#include "cuda_backend.h"

#if !defined(WAVEISO_CUDA_ARCHITECTURES) || !defined(WAVEISO_CUDA_ALL_COMPOSITIONS) || \
    !defined(WAVEISO_CUDA_ALL_SURFACE_FINDERS)
#error "WAVEISO_CUDA_ARCHITECTURES, WAVEISO_CUDA_ALL_COMPOSITIONS and WAVEISO_CUDA_ALL_SURFACE_FINDERS must be defined by the build"
#endif

namespace waveiso {

namespace {

// Launch-free probe: its attributes exist only if this build has code the device can run.
__global__ void probe_kernel() {}

std::string version_string(int v) { return std::to_string(v / 1000) + "." + std::to_string(v % 1000 / 10); }

CudaStatus probe() {
  CudaStatus s;
  s.compiled = true;
  s.all_compositions = WAVEISO_CUDA_ALL_COMPOSITIONS != 0;
  s.all_surface_finders = WAVEISO_CUDA_ALL_SURFACE_FINDERS != 0;
  int driver = 0, runtime = 0;
  cudaDriverGetVersion(&driver); // 0 when no driver is installed
  cudaRuntimeGetVersion(&runtime);
  if (driver == 0) {
    s.reason = "no CUDA driver (libcuda.so.1 not found)";
    return s;
  }
  if (driver < runtime) {
    s.reason = "CUDA driver too old: it supports CUDA " + version_string(driver) + ", this build needs " +
               version_string(runtime);
    return s;
  }
  int count = 0;
  if (const cudaError_t e = cudaGetDeviceCount(&count); e != cudaSuccess) {
    s.reason = std::string("no CUDA device: ") + cudaGetErrorString(e);
    return s;
  }
  if (count == 0) {
    s.reason = "no CUDA device: none found";
    return s;
  }
  int device = 0;
  cudaDeviceProp p{};
  if (const cudaError_t e = cudaGetDevice(&device); e != cudaSuccess) {
    s.reason = std::string("no CUDA device: ") + cudaGetErrorString(e);
    return s;
  }
  if (const cudaError_t e = cudaGetDeviceProperties(&p, device); e != cudaSuccess) {
    s.reason = std::string("no CUDA device: ") + cudaGetErrorString(e);
    return s;
  }
  char text[320];
  std::snprintf(text, sizeof text, "%s (compute capability %d.%d, %d SMs, %.0f GiB)", p.name, p.major,
                p.minor, p.multiProcessorCount, double(p.totalGlobalMem) / double(1ull << 30));
  s.device = text;
  cudaFuncAttributes attributes{};
  if (const cudaError_t e = cudaFuncGetAttributes(&attributes, probe_kernel); e != cudaSuccess) {
    s.reason = "no usable CUDA device: " + s.device + ": " + cudaGetErrorString(e) +
               " (this build has code for CUDA architectures " WAVEISO_CUDA_ARCHITECTURES ")";
    return s;
  }
  s.available = true;
  return s;
}

} // namespace

const CudaStatus& cuda_status() {
  static const CudaStatus status = probe(); // thread-safe once (C++11 statics)
  return status;
}

} // namespace waveiso
