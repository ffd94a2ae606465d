// What a CudaScene holds (CUDA-side code only): the scene blob in device memory and its view.
//
// The wavelet hierarchy's reconstruction kernels live apart (cuda_lod.h) and keep every level's
// coefficients on the device; rendering that mixed-level scene on the device (a LodSceneView
// over those levels plus the LOD octree) is the next step, and would rebase a LodSceneView as
// `view` is rebased here. The render kernels read the grid through `view` and never see where
// its values came from.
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
