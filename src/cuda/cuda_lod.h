// The wavelet reconstruction kernels (paper §3.5) as LodReconstruction's step 3 on the device.
// Plain C++ to its users, as cuda_backend.h.
//
// LodReconstruction keeps what is cheap and sequential on the host: activation (the shared rule
// of wavelet/gather.h over a few thousand chunks), the needed set and the incremental plan of
// which chunks to redo. This class runs the gathers of those chunks on the device, per level and
// coarse to fine, one kernel per axis as the paper does: z (which also reads the source block,
// coarse coefficients and the details of active chunks), then y, then x, each in blocks of k×k
// threads per chunk, each thread one 1-D convolution over a beam (gather.h's synthesize_beam
// sums; the same code the CPU runs). The device keeps every level's coefficients, so a chunk
// kept from the previous frame is not sent again; the redone chunks come back to the host in one
// copy per level, for the octree's min/max (step 4), which stays on the host.
//
// The paper's first kernel also evaluates the error metric and marks the neighbourhood; here the
// host does both (with the same activation function), because it plans the launch from them: a
// round trip of the flags would cost more than evaluating them.
#pragma once

#include <memory>

#include "../core/wavelet_hierarchy.h"
#include "../cpu/lod_reconstruction.h"
#include "cuda_backend.h"

namespace waveiso {

struct CudaLodTimings {
  double kernel_ms = 0;   // the gather kernels of the last frame (CUDA events)
  double transfer_ms = 0; // flags and work lists up, reconstructed chunks down
  int launches = 0;
};

class CudaChunkReconstructor final : public ChunkReconstructor {
 public:
  // Uploads the hierarchy (its coarsest level and details) as one blob, src/core/hierarchy_blob.h.
  // BackendUnavailable without a device.
  explicit CudaChunkReconstructor(const WaveletHierarchy& hierarchy);
  ~CudaChunkReconstructor() override;
  CudaChunkReconstructor(const CudaChunkReconstructor&) = delete;
  CudaChunkReconstructor& operator=(const CudaChunkReconstructor&) = delete;

  bool holds(const LodReconstruction& lod) const override;
  void reconstruct(const LodReconstruction& lod, int level, const Work& work) override;
  void finish(const LodReconstruction& lod, std::vector<std::vector<float>>& coefficients) override;

  // lod's scene on the device: the levels this reconstructor holds and lod's octree (min/max
  // and stop flags), uploaded now with the view itself; the device address of that view, valid
  // until the next call. For CudaRenderer's multiresolution frames.
  const LodSceneView* upload_view(const LodReconstruction& lod);

  const CudaLodTimings& timings() const; // of the frame since the last finish()
  std::size_t device_bytes() const;      // hierarchy + levels + scratch on the device

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

} // namespace waveiso
