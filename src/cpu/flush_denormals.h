// Flush-to-zero and denormals-are-zero for the scope of one surface tile, restored on exit.
//
// Why: LR81 with a fixed iteration budget (the paper's Figure 4 setting) keeps subdividing after
// the root has converged to float resolution; the control points of the shrinking piece then
// pass through the denormal range (below 2^-126) before they reach zero, and each operation on a
// denormal takes a slow path on x86 CPUs. On the degree-9 surface of Figure 4 that was more than
// half of the root finding (BENCHMARKS.md, Figure 4). Flushing them changes values only below
// 2^-126, where the surface coefficients (scaled to a largest magnitude of 1, surface.h) carry no
// information: the hit is the same to float resolution, found in fewer iterations. The guard is
// applied to every surface method alike (surface_kernel.h), and it saves and restores the control
// register, so that the thread pool's other work (the volume renderer) is unaffected.
// On other architectures it does nothing (the default floating-point environment is kept).
#pragma once

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define WAVEISO_HAS_MXCSR 1
#endif

namespace waveiso::cpu {

class FlushDenormals {
 public:
#ifdef WAVEISO_HAS_MXCSR
  static constexpr unsigned kFlushToZero = 0x8000u, kDenormalsAreZero = 0x0040u; // MXCSR bits 15, 6
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~FlushDenormals() { _mm_setcsr(saved_); }
#else
  FlushDenormals() = default;
#endif
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
#ifdef WAVEISO_HAS_MXCSR
  unsigned saved_;
#endif
};

} // namespace waveiso::cpu
