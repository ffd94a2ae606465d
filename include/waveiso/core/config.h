// Single-source annotations (DESIGN §7, after pbrt-v4's PBRT_CPU_GPU and NanoVDB's __hostdev__).
//
// Every function of the header-only core carries WAVEISO_HD so that the host compiler builds the
// CPU backend and nvcc builds the CUDA backend from the same text. Host/device divergence is kept
// to this file, but for three host-only fast paths whose results are bitwise those of the
// portable code that nvcc compiles: the gamma table (render/gamma.h) and the vector forms of
// hit_gradient (render/ray_hit.h) and of the leaf-list test (accel/leaf_list.h). The host code of
// an nvcc translation unit takes the portable forms, so a program that links both has two
// bodies of those inline functions, which give the same bits whichever the linker keeps.
#pragma once

#if defined(__CUDACC__)
#define WAVEISO_HD __host__ __device__
#else
#define WAVEISO_HD
#endif

// Full unrolling of loops whose trip count depends only on template parameters. Every loop of
// the composition and root-finding kernels is of this kind; unrolled, their arrays live in
// registers. This replaces the paper's source-to-source "flattening" step (§3.6).
#define WAVEISO_PRAGMA(x) _Pragma(#x)
#if defined(__CUDACC__)
#define WAVEISO_UNROLL WAVEISO_PRAGMA(unroll)
#elif defined(__clang__)
#define WAVEISO_UNROLL WAVEISO_PRAGMA(clang loop unroll(full))
#elif defined(__GNUC__)
#define WAVEISO_UNROLL WAVEISO_PRAGMA(GCC unroll 64)
#else
#define WAVEISO_UNROLL
#endif

// Forced inlining, for the small functions of the per-ray hot path that GCC keeps out of line
// once the tile's trace has grown large (its unit-growth limits), so that each call passes its
// arrays through memory: the cell walker, the cell gather and range test, the box clip, the
// octree walker's push and first_child, the composition's basis products. Inlined,
// a single-threaded Bucky frame takes 213 instead of 251 ms tri-linear, 335 instead of 372 ms
// tri-cubic. Not everything gains: the octree walker's next_leaf inlined made the tri-cubic frame
// about 4 % slower (BENCHMARKS.md, Table 3). nvcc inlines these anyway.
#if defined(__CUDACC__)
#define WAVEISO_INLINE __forceinline__
#elif defined(__GNUC__)
#define WAVEISO_INLINE [[gnu::always_inline]] inline
#else
#define WAVEISO_INLINE inline
#endif

// Kept out of line by GCC and Clang on the host even where a caller flattens everything it
// calls (the CPU's AVX2 twins, src/cpu/cpu_isa.h): for the octree walker's next_leaf, inlined
// into the tile loop, frames were slower. nvcc decides alone.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define WAVEISO_HOST_NOINLINE [[gnu::noinline]]
#else
#define WAVEISO_HOST_NOINLINE
#endif

namespace waveiso {

// Degrees of the tensor-product B-spline that waveiso renders (DESIGN §1).
inline constexpr int kMinDegree = 1;
inline constexpr int kMaxDegree = 3;

template <int D>
inline constexpr bool kSupportedDegree = (D >= kMinDegree && D <= kMaxDegree);

} // namespace waveiso
