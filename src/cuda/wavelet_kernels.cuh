// The gather kernels of one fine level (paper §3.5): z, y, x, one block of k×k threads per chunk
// of the work list, each thread one beam at a time. Their bodies are wavelet/gather_job.h's,
// which the host runs in tests; their per-beam steps (tap windows and weights, the source
// reads, synthesize_beam) are also those of the CPU's reconstruction.
#pragma once

#include "waveiso/wavelet/gather_job.h"

namespace waveiso::cuda {

__device__ inline int block_thread() { return threadIdx.y * blockDim.x + threadIdx.x; }
__device__ inline int block_threads() { return blockDim.x * blockDim.y; }

__global__ void gather_z(wavelet::GatherJob j) {
  wavelet::GatherSpan sp[3];
  wavelet::job_spans(j, blockIdx.x, sp);
  for (int beam = block_thread(); beam < wavelet::z_beams(sp); beam += block_threads())
    wavelet::gather_z_beam(j, blockIdx.x, sp, beam);
}

__global__ void gather_y(wavelet::GatherJob j) {
  wavelet::GatherSpan sp[3];
  wavelet::job_spans(j, blockIdx.x, sp);
  for (int beam = block_thread(); beam < wavelet::y_beams(sp); beam += block_threads())
    wavelet::gather_y_beam(j, blockIdx.x, sp, beam);
}

__global__ void gather_x(wavelet::GatherJob j) {
  wavelet::GatherSpan sp[3];
  wavelet::job_spans(j, blockIdx.x, sp);
  for (int beam = block_thread(); beam < wavelet::x_beams(sp); beam += block_threads())
    wavelet::gather_x_beam(j, blockIdx.x, sp, beam);
}

} // namespace waveiso::cuda
