// The instruction sets the CPU renderer's tile loops are compiled for, and the one this CPU runs.
//
// The library's baseline is the compiler's default for the target (SSE2 on x86-64), so that one
// build runs on every CPU of its architecture. On x86-64 with GCC or Clang the tile loops of the
// default exact method and of sampling also have AVX2 twins (render_select.h): the loop's block
// tracers, the same source flattened into functions compiled with the AVX2 target attribute
// (avx2_twin, render_kernel.h), chosen at run time where the CPU has AVX2; the per-block
// culling stays baseline code. Products and sums stay rounded one by one (-ffp-contract=off,
// no FMA), so the twins give the same frames bit for bit (tests/cpp/test_cpu_isa.cpp). The gain
// is the AVX2 code, not the flattening: flattened baseline loops were slower than the
// unflattened ones (tri-cubic Bucky, one thread: 304 against 274 ms; the twins 256 ms), which
// is why the octree walker's next_leaf stays out of line in the twins too
// (WAVEISO_HOST_NOINLINE, core/config.h; 1.5 % more off that frame).
//
// Why a target attribute on flattened functions rather than a translation unit compiled with
// -mavx2: every header function inlined into that unit would also be emitted there, compiled for
// AVX2, under the same name as the baseline's copy, and the linker keeps one of them, so a CPU
// without AVX2 could run AVX2 code. Here AVX2 code exists only inside the twins' own bodies; a
// callee the compiler does not inline stays the baseline's.
#pragma once

namespace waveiso::cpu {

enum class CpuIsa { kBaseline, kAvx2 };

// GCC and Clang on x86-64 (Clang defines __GNUC__; clang-cl does not, and lacks the run-time
// check's library). Not on Windows: GCC there does not align the stack for spilled AVX values.
// Not where the build turned them off (CMake's WAVEISO_CPU_AVX2_TWINS).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(_WIN32) && !defined(WAVEISO_NO_AVX2_TWINS)
#define WAVEISO_HAVE_AVX2_TWINS 1
#endif

// kAvx2 where this build has the twins and the CPU (and its OS) runs AVX2, else kBaseline.
CpuIsa best_cpu_isa();

// "avx2" or "baseline", as the renderers' statistics report it.
const char* isa_name(CpuIsa isa);

} // namespace waveiso::cpu
