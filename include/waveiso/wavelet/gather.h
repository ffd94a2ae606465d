// One chunk's reconstruction by gathering (paper §3.5), as the CPU (src/cpu/lod_reconstruction.cpp)
// and the CUDA kernels (src/cuda/wavelet_kernels.cuh) both run it, plus the activation rule.
//
// The fine nodes f0 + [0, nf) of a chunk, per axis, are a separable synthesis of the coarse nodes
// m0 + [0, nm) that their taps reach (lifting.h's gather form):
//
//   x(f) = Σ_m h[f - 2m] s(m) + g[f - 2m] d(m),   f - 2m in [taps.lo, taps.hi].
//
// In 3-D the source is the 8 subbands of the coarse block (band bits: 1 x, 2 y, 4 z high-pass):
// band 0 the coarse level's coefficients, clamped beyond its window (DESIGN §1), bands 1..7 the
// details of active chunks, zero elsewhere (an inactive chunk's details are treated as 0, and
// outside the window they are 0). Synthesis along z merges band pairs (b, b|4), then y (b, b|2),
// then x (0, 1): 8 → 4 → 2 → 1. Each output is one 1-D convolution over a beam of the previous
// stage, summed in ascending m on both backends.
#pragma once

#include <cstddef>
#include <cstdint>

#include "waveiso/wavelet/lifting.h"

namespace waveiso::wavelet {

WAVEISO_HD constexpr int half_ceil(int a) { return -half_floor(-a); }

// floor(a / b) for b > 0.
WAVEISO_HD constexpr int floor_div(int a, int b) { return (a >= 0) ? a / b : -((b - 1 - a) / b); }

// Chunk c of an axis holds the nodes [(c-1)k, ck) (src/core/wavelet_hierarchy.h).
WAVEISO_HD constexpr int chunk_of(int node, int k) { return floor_div(node, k) + 1; }

// One axis of one chunk's gather.
struct GatherSpan {
  int f0, nf; // fine nodes f0 + [0, nf)
  int m0, nm; // coarse nodes m0 + [0, nm) that they read
};

// The span of chunk `chunk` of a fine level whose window is [-kMargin, fine_hi].
template <class T>
WAVEISO_HD inline GatherSpan gather_span(int chunk, int k, int fine_hi, const SynthesisTaps<T>& taps) {
  GatherSpan s;
  s.f0 = (chunk - 1) * k > -kMargin ? (chunk - 1) * k : -kMargin;
  s.nf = (chunk * k - 1 < fine_hi ? chunk * k - 1 : fine_hi) - s.f0 + 1;
  s.m0 = half_ceil(s.f0 - taps.hi);
  s.nm = half_floor(s.f0 + s.nf - 1 - taps.lo) - s.m0 + 1;
  return s;
}

// The source indices [first, last] (i = m - m0) that fine node f0 + j reads.
template <class T>
WAVEISO_HD inline void tap_window(const SynthesisTaps<T>& taps, const GatherSpan& s, int j, int& first,
                                  int& last) {
  const int f = s.f0 + j;
  first = half_ceil(f - taps.hi) - s.m0;
  last = half_floor(f - taps.lo) - s.m0;
  first = first < 0 ? 0 : first;
  last = last >= s.nm ? s.nm - 1 : last;
}

// The low- and high-pass weights of source i for fine node f0 + j.
template <class T>
WAVEISO_HD inline void tap_weights(const SynthesisTaps<T>& taps, const GatherSpan& s, int j, int i, T& wh,
                                   T& wg) {
  const int t = s.f0 + j - 2 * (s.m0 + i) - kTapLo;
  wh = taps.h[t];
  wg = taps.g[t];
}

// One output of a 1-D synthesis: fine node f0 + j from the beams lo[i·stride] (low pass) and
// hi[i·stride] (high pass), i over its tap window.
template <class T>
WAVEISO_HD inline T synthesize_beam(const SynthesisTaps<T>& taps, const GatherSpan& s, int j, const T* lo,
                                    const T* hi, std::ptrdiff_t stride) {
  int first, last;
  tap_window(taps, s, j, first, last);
  T acc = T(0);
  for (int i = first; i <= last; ++i) {
    T wh, wg;
    tap_weights(taps, s, j, i, wh, wg);
    acc += wh * lo[i * stride] + wg * hi[i * stride];
  }
  return acc;
}

// What the gathers of one fine level read: the coarse level l+1 (node window [-kMargin, hi],
// x fastest) and its details (chunk by chunk, k³ nodes × 7 bands, node x fastest, band b at
// b - 1), with the coarse level's activation flags. Host or device pointers.
struct GatherSource {
  const float* coeff;
  int nodes[3]; // stored nodes per axis (hi + kMargin + 1)
  const float* details;
  const std::uint8_t* active; // per coarse chunk
  int chunks[3];
  int k;
};

inline constexpr int kDetailBands = 7;

// Where coarse node m of one axis lives: its stored (clamped) index, whether it lies in the
// window (details exist), and its chunk and offset in that chunk.
struct SourceIndex {
  int stored, chunk, local;
  bool inside;
};

WAVEISO_HD inline SourceIndex source_index(int m, int nodes, int k) {
  SourceIndex r;
  const int hi = nodes - 1 - kMargin;
  const int c = m < -kMargin ? -kMargin : (m > hi ? hi : m);
  r.stored = c + kMargin;
  r.inside = c == m;
  r.chunk = chunk_of(m, k);
  r.local = m - (r.chunk - 1) * k;
  return r;
}

// The 8 subband values of one coarse node (x, y, z its per-axis indices), out[0..7].
WAVEISO_HD inline void read_source(const GatherSource& src, const SourceIndex& x, const SourceIndex& y,
                                   const SourceIndex& z, float (&out)[8]) {
  out[0] = src.coeff[(std::int64_t(z.stored) * src.nodes[1] + y.stored) * src.nodes[0] + x.stored];
  bool detail = x.inside && y.inside && z.inside;
  std::int64_t chunk = 0;
  if (detail) {
    chunk = (std::int64_t(z.chunk) * src.chunks[1] + y.chunk) * src.chunks[0] + x.chunk;
    detail = src.active[chunk] != 0;
  }
  if (!detail) {
    for (int b = 1; b < 8; ++b) out[b] = 0.0f;
    return;
  }
  const std::int64_t k = src.k;
  const float* d = src.details + (chunk * k * k * k + (z.local * k + y.local) * k + x.local) * kDetailBands;
  for (int b = 1; b < 8; ++b) out[b] = d[b - 1];
}

// The chunk of the next coarser level that holds chunk c's parent, per axis (parents_per_axis:
// that level's chunk count, which the last chunk's parent is clamped into).
WAVEISO_HD inline int parent_chunk(int c, int k, int parents_per_axis) {
  const int p = chunk_of(half_floor((c - 1) * k), k);
  return p < parents_per_axis - 1 ? p : parents_per_axis - 1;
}

// The centre of chunk c of level l along one axis, in level-0 node units: level-l node m sits at
// 2^l·m (odd degree) or 2^l·m + (2^l - 1)/2 (even degree, the dual positions of lifting.h).
WAVEISO_HD inline double chunk_centre(int c, int k, int level, int degree) {
  const double scale = double(1 << level);
  const double dual_shift = (degree % 2 == 0) ? (scale - 1.0) / 2.0 : 0.0;
  return scale * ((c - 1) * k + (k - 1) / 2.0) + dual_shift;
}

// The paper's activation rule for one chunk of level l >= 1 (its details refine level l-1):
// its parent is active (or l is the coarsest level), its activation range holds the isovalue,
// and s / dist > ε, s the diameter of one of its nodes in world units (scale · |spacing|: the
// paper's node diameter) and dist the distance from the eye to the chunk's centre. ε = 0
// activates every chunk.
WAVEISO_HD inline bool chunk_is_active(bool parent_active, float range_lo, float range_hi, float iso,
                                       const double (&centre)[3], const double (&eye)[3], double size,
                                       float epsilon) {
  if (epsilon == 0.0f) return true;
  if (!parent_active || !(range_lo <= iso && iso <= range_hi)) return false;
  const double dx = centre[0] - eye[0], dy = centre[1] - eye[1], dz = centre[2] - eye[2];
  return size > double(epsilon) * sqrt(dx * dx + dy * dy + dz * dz);
}

} // namespace waveiso::wavelet
