#include "cpu_isa.h"

namespace waveiso::cpu {

CpuIsa best_cpu_isa() {
#ifdef WAVEISO_HAVE_AVX2_TWINS
  // libgcc's and compiler-rt's check includes the OS's saving of the vector registers (XCR0)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return CpuIsa::kAvx2;
#endif
  return CpuIsa::kBaseline;
}

const char* isa_name(CpuIsa isa) { return isa == CpuIsa::kAvx2 ? "avx2" : "baseline"; }

} // namespace waveiso::cpu
