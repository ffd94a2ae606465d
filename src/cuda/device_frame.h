// A frame's outputs on the device (depth, normal, RGBA, level), grown as needed, and their
// download into a Frame: what every CUDA renderer's kernel writes (host code of the CUDA backend).
#pragma once

#include <cuda_runtime.h>

#include <cstddef>
#include <cstdint>

#include "../cpu/render.h"
#include "device_memory.h"

namespace waveiso::cuda {

struct FrameBuffers {
  std::size_t pixels = 0; // capacity
  DeviceMemory depth, normal, rgba, level;

  // Points a kernel job's outputs (its depth, normal, rgba and level) at these buffers.
  template <class Job>
  void bind_outputs(Job& job) const {
    job.depth = depth.get<float>();
    job.normal = normal.get<float>();
    job.rgba = rgba.get<uchar4>();
    job.level = level.get<std::uint8_t>();
  }

  void reserve(std::size_t n) {
    if (n <= pixels) return;
    depth = DeviceMemory(); // free first: the old and new buffers need not fit together
    normal = DeviceMemory();
    rgba = DeviceMemory();
    level = DeviceMemory();
    pixels = 0;
    depth = DeviceMemory(n * sizeof(float));
    normal = DeviceMemory(3 * n * sizeof(float));
    rgba = DeviceMemory(n * sizeof(uchar4));
    level = DeviceMemory(n);
    pixels = n;
  }

  // The first frame.width × frame.height pixels into `frame` (its buffers allocated: make_frame).
  void download(Frame& frame) const {
    const std::size_t n = std::size_t(frame.width) * frame.height;
    check(cudaMemcpy(frame.depth.data(), depth.get(), n * sizeof(float), cudaMemcpyDeviceToHost), "cudaMemcpy (depth)");
    check(cudaMemcpy(frame.normal.data(), normal.get(), 3 * n * sizeof(float), cudaMemcpyDeviceToHost),
          "cudaMemcpy (normal)");
    check(cudaMemcpy(frame.rgba.data(), rgba.get(), n * sizeof(uchar4), cudaMemcpyDeviceToHost), "cudaMemcpy (rgba)");
    check(cudaMemcpy(frame.level.data(), level.get(), n, cudaMemcpyDeviceToHost), "cudaMemcpy (level)");
  }
};

} // namespace waveiso::cuda
