// The gathers of one fine level's work list, beam by beam: the bodies of the CUDA kernels
// (src/cuda/wavelet_kernels.cuh: one block of k×k threads per chunk, each thread a beam at a
// time), written as functions of (chunk, beam) so that the host runs exactly the same code in
// tests (tests/cpp/test_gather_job.cpp) without a GPU.
//
// Per chunk w the scratch holds Z (4 bands × nf_z × nm_y × nm_x, after z) and then Y (2 bands ×
// nf_z × nf_y × nm_x, after y), the layouts of the CPU's reconstruction; x writes the fine level
// in place and a dense copy (k³ per chunk, x fastest) for the host. Sums run in ascending source
// order, as on the CPU.
#pragma once

#include <cstdint>

#include "waveiso/wavelet/gather.h"

namespace waveiso::wavelet {

struct GatherJob {
  GatherSource src;                // level l + 1
  SynthesisTaps<float> taps;
  int fine_hi[3], fine_nodes[3];   // level l's window
  float* fine;                     // level l's coefficients
  const int* chunks;               // the work list, 3 ints (x, y, z) per chunk
  float* scratch;
  std::int64_t scratch_per_chunk;  // floats, at least gather_scratch_floats(k, taps)
  float* staging;                  // k³ floats per chunk
};

// Scratch for the largest block any chunk reads (nm <= (k - 1 + taps.hi - taps.lo) / 2 + 2).
WAVEISO_HD inline std::int64_t gather_scratch_floats(int k, const SynthesisTaps<float>& taps) {
  const std::int64_t nm = (k - 1 + taps.hi - taps.lo) / 2 + 2;
  return 4 * nm * nm * k + 2 * nm * k * k;
}

WAVEISO_HD inline void job_spans(const GatherJob& j, int w, GatherSpan (&sp)[3]) {
  for (int a = 0; a < 3; ++a) sp[a] = gather_span(j.chunks[3 * w + a], j.src.k, j.fine_hi[a], j.taps);
}

// z: beam (mx, my) of the coarse block; Z[b](jz, my, mx) = Σ wh·S[b] + wg·S[b|4], b = 0..3.
WAVEISO_HD inline int z_beams(const GatherSpan (&sp)[3]) { return sp[0].nm * sp[1].nm; }
WAVEISO_HD inline void gather_z_beam(const GatherJob& j, int w, const GatherSpan (&sp)[3], int beam) {
  float* Z = j.scratch + w * j.scratch_per_chunk;
  const int plane = sp[0].nm * sp[1].nm, nz = plane * sp[2].nf;
  const int mx = beam % sp[0].nm, my = beam / sp[0].nm;
  const SourceIndex ix = source_index(sp[0].m0 + mx, j.src.nodes[0], j.src.k);
  const SourceIndex iy = source_index(sp[1].m0 + my, j.src.nodes[1], j.src.k);
  for (int jz = 0; jz < sp[2].nf; ++jz) {
    int first, last;
    tap_window(j.taps, sp[2], jz, first, last);
    float acc[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int i = first; i <= last; ++i) {
      float wh, wg, v[8];
      tap_weights(j.taps, sp[2], jz, i, wh, wg);
      read_source(j.src, ix, iy, source_index(sp[2].m0 + i, j.src.nodes[2], j.src.k), v);
      for (int b = 0; b < 4; ++b) acc[b] += wh * v[b] + wg * v[b | 4];
    }
    for (int b = 0; b < 4; ++b) Z[b * nz + jz * plane + beam] = acc[b];
  }
}

// y: beam (mx, jz); Y[b](jz, jy, mx) = Σ wh·Z[b] + wg·Z[b|2], b = 0, 1.
WAVEISO_HD inline int y_beams(const GatherSpan (&sp)[3]) { return sp[0].nm * sp[2].nf; }
WAVEISO_HD inline void gather_y_beam(const GatherJob& j, int w, const GatherSpan (&sp)[3], int beam) {
  const int nx = sp[0].nm, plane = nx * sp[1].nm, nz = plane * sp[2].nf;
  const float* Z = j.scratch + w * j.scratch_per_chunk;
  float* Y = j.scratch + w * j.scratch_per_chunk + 4 * nz;
  const int ny = nx * sp[1].nf * sp[2].nf;
  const int mx = beam % nx, jz = beam / nx;
  for (int b = 0; b < 2; ++b) {
    const float* lo = Z + b * nz + jz * plane + mx;
    const float* hi = Z + (b | 2) * nz + jz * plane + mx;
    for (int jy = 0; jy < sp[1].nf; ++jy)
      Y[b * ny + (jz * sp[1].nf + jy) * nx + mx] = synthesize_beam(j.taps, sp[1], jy, lo, hi, nx);
  }
}

// x: beam (jy, jz); the level's coefficients, and their copy for the host.
WAVEISO_HD inline int x_beams(const GatherSpan (&sp)[3]) { return sp[1].nf * sp[2].nf; }
WAVEISO_HD inline void gather_x_beam(const GatherJob& j, int w, const GatherSpan (&sp)[3], int beam) {
  const int nx = sp[0].nm, nz = nx * sp[1].nm * sp[2].nf;
  const float* Y = j.scratch + w * j.scratch_per_chunk + 4 * nz;
  const int ny = nx * sp[1].nf * sp[2].nf, k = j.src.k;
  const int jy = beam % sp[1].nf, jz = beam / sp[1].nf;
  const float* lo = Y + (jz * sp[1].nf + jy) * nx;
  float* out = j.fine + (std::int64_t(sp[2].f0 + jz + kMargin) * j.fine_nodes[1] + (sp[1].f0 + jy + kMargin)) *
                            j.fine_nodes[0] +
               (sp[0].f0 + kMargin);
  float* copy = j.staging + (std::int64_t(w) * k + jz) * k * k + jy * k;
  for (int jx = 0; jx < sp[0].nf; ++jx) {
    const float v = synthesize_beam(j.taps, sp[0], jx, lo, lo + ny, 1);
    out[jx] = v;
    copy[jx] = v;
  }
}

// The host's side of a launch: the dense copies (k³ floats per chunk, from gather_x_beam) of the
// n chunks of `chunks` (3 ints each) into `level`, a fine level of job's geometry (window
// [-kMargin, fine_hi], fine_nodes per axis, x fastest).
WAVEISO_HD inline void unpack_chunks(const GatherJob& job, const int* chunks, int n, const float* copies,
                                     float* level) {
  const int k = job.src.k;
  for (int w = 0; w < n; ++w) {
    GatherSpan sp[3];
    for (int a = 0; a < 3; ++a) sp[a] = gather_span(chunks[3 * w + a], k, job.fine_hi[a], job.taps);
    for (int jz = 0; jz < sp[2].nf; ++jz)
      for (int jy = 0; jy < sp[1].nf; ++jy) {
        const float* src = copies + ((std::int64_t(w) * k + jz) * k + jy) * k;
        float* dst = level + (std::int64_t(sp[2].f0 + jz + kMargin) * job.fine_nodes[1] + (sp[1].f0 + jy + kMargin)) *
                                 job.fine_nodes[0] +
                     (sp[0].f0 + kMargin);
        for (int jx = 0; jx < sp[0].nf; ++jx) dst[jx] = src[jx];
      }
  }
}

} // namespace waveiso::wavelet
