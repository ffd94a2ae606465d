// What a CudaScene holds (CUDA-side code only): the scene blob in device memory and its view.
//
// A multiresolution scene lives apart (cuda_lod.h): the hierarchy's blob, every level's
// reconstructed coefficients and the LOD octree, read by the render kernels through a
// LodSceneView rebased onto them as `view` is rebased here.
#pragma once

#include "../core/scene_blob.h"
#include "cuda_backend.h"
#include "device_memory.h"

namespace waveiso {

struct CudaScene::Impl {
  cuda::DeviceMemory blob;
  SceneBlobHeader layout;
  SceneView view; // rebased onto `blob`
  Vec3<double> origin, spacing;
  double pack_ms = 0, upload_ms = 0;
};

} // namespace waveiso
