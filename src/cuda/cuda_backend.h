// The CUDA backend's host interface: plain C++, no CUDA types, so that host code compiled by the
// C++ compiler alone (the Python module, tests, benchmarks) can use it.
//
// CudaRenderer takes the CPU renderer's inputs and returns its Frame; the difference is that
// the scene lives on the device. upload() copies it there once (one pointer-free blob,
// src/core/scene_blob.h), and every render of that scene reuses it. Builds without CUDA get the
// same interface from cuda_unavailable.cpp, where cuda_status() says so and every entry point
// throws BackendUnavailable; nothing here touches a device before upload() or render().
//
// The wavelet hierarchy's reconstruction kernels are cuda_lod.h's CudaChunkReconstructor, a
// step of LodReconstruction; frames of its mixed-level scene still render on the CPU.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "../core/octree.h"
#include "../core/volume.h"
#include "../cpu/render.h"

namespace waveiso {

// Whether this build and this machine can run the CUDA backend.
struct CudaStatus {
  bool compiled = false;  // the build has the CUDA backend
  bool available = false; // ... and found a device it can run on
  std::string reason;     // why not, one line (empty when available)
  std::string device;     // "NVIDIA H100 80GB HBM3 (compute capability 9.0, 132 SMs, 79 GiB)"
  // Every composition has kernels, or SB2 alone (WAVEISO_CUDA_KERNELS=default, the Python
  // extension's build); every root finder and the sampling method always do.
  bool all_compositions = false;
  // Surfaces (cuda_surface.h): kernels for every root finder, or LR81 alone (the same build
  // option); every method, composition and degree always.
  bool all_surface_finders = false;
};

// Probes the driver and device once (later calls return the first answer); never throws.
const CudaStatus& cuda_status();

// The CUDA backend cannot run: not compiled in, no driver, no device, or no code for the device.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a CUDA frame's time went. render_ms of the Frame is kernel + download, as measured on
// the host; the kernel time comes from CUDA events around the launch.
struct CudaTimings {
  double kernel_ms = 0;   // the render kernel (and the cull kernel before it) on the device
  double download_ms = 0; // depth, normal and RGBA back to host memory
};

class CudaChunkReconstructor; // cuda_lod.h
class LodReconstruction;      // src/cpu/lod_reconstruction.h

// A scene (volume + octree of one degree) on the device. Move-only; frees the device memory.
class CudaScene {
 public:
  CudaScene(CudaScene&&) noexcept;
  CudaScene& operator=(CudaScene&&) noexcept;
  ~CudaScene();

  int degree() const;
  std::size_t bytes() const;  // size of the blob on the device
  double pack_ms() const;     // writing the blob into pinned host memory
  double upload_ms() const;   // copying it to the device (the transfer alone)

  struct Impl;
  explicit CudaScene(std::unique_ptr<Impl> impl);
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class CudaRenderer {
 public:
  static constexpr int kDefaultBlockX = 8, kDefaultBlockY = 8; // pixels per thread block (tile)

  CudaRenderer();
  ~CudaRenderer();
  CudaRenderer(const CudaRenderer&) = delete;
  CudaRenderer& operator=(const CudaRenderer&) = delete;

  // The threads per block as a tile of x × y pixels; std::invalid_argument unless both are >= 1,
  // x·y is a multiple of 32 (whole warps) and at most 1024. A frame whose kernel cannot run that
  // many threads (its registers: 256 or fewer for degree 3) throws std::invalid_argument too.
  void set_block(int x, int y) {
    if (x < 1 || y < 1 || x * y > 1024 || (x * y) % 32 != 0)
      throw std::invalid_argument("thread block of " + std::to_string(x) + "x" + std::to_string(y) +
                                  " pixels: expected x, y >= 1 with x*y a multiple of 32, at most 1024");
    block_x_ = x;
    block_y_ = y;
  }
  int block_x() const { return block_x_; }
  int block_y() const { return block_y_; }

  // The scene on the device. BackendUnavailable without a usable device; std::invalid_argument
  // when the octree does not cover the volume.
  CudaScene upload(const Volume& volume, const Octree& tree);

  // One frame of an uploaded scene (inputs checked as by the CPU renderer: check_render_inputs).
  // BackendUnavailable for a composition without kernels in this build (CudaStatus).
  Frame render(const CudaScene& scene, const Camera& camera, float iso, const RenderSettings& settings,
               CudaTimings* timings = nullptr);

  // upload() and render() in one: the CPU renderer's signature.
  Frame render(const Volume& volume, const Octree& tree, const Camera& camera, float iso,
               const RenderSettings& settings, CudaTimings* timings = nullptr);

  // A multiresolution frame: the levels that `device` reconstructed in lod's last update()
  // (std::invalid_argument if that update ran elsewhere), with lod's octree uploaded per frame.
  // SB2 with every root finder, or the sampling method; BackendUnavailable for the others.
  Frame render(const LodReconstruction& lod, CudaChunkReconstructor& device, const Camera& camera, float iso,
               const RenderSettings& settings, CudaTimings* timings = nullptr);

  struct Buffers; // frame outputs on the device (defined where CUDA is)

 private:
  std::unique_ptr<Buffers> buffers_; // grown as needed
  int block_x_ = kDefaultBlockX, block_y_ = kDefaultBlockY;
};

} // namespace waveiso
