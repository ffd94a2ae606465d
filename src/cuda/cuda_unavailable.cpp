// The CUDA backend's interface in a build without CUDA (no nvcc, or WAVEISO_CUDA=OFF): the status
// says why, and every entry point that would need a device throws BackendUnavailable. Input
// checks still come first, so bad input gets the same message on every build.
#include <string>

#include "../core/scene_blob.h"
#include "cuda_backend.h"
#include "cuda_lod.h"
#include "cuda_surface.h"

namespace waveiso {

namespace {
const char* const kReason = "not compiled in (waveiso was built without nvcc, or with WAVEISO_CUDA=OFF)";

[[noreturn]] void unavailable() { throw BackendUnavailable(std::string("CUDA backend not available: ") + kReason); }
} // namespace

const CudaStatus& cuda_status() {
  static const CudaStatus status{false, false, kReason, "", false, false};
  return status;
}

struct CudaScene::Impl {};
CudaScene::CudaScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CudaScene::CudaScene(CudaScene&&) noexcept = default;
CudaScene& CudaScene::operator=(CudaScene&&) noexcept = default;
CudaScene::~CudaScene() = default;
int CudaScene::degree() const { unavailable(); }
std::size_t CudaScene::bytes() const { unavailable(); }
double CudaScene::pack_ms() const { unavailable(); }
double CudaScene::upload_ms() const { unavailable(); }

struct CudaRenderer::Buffers {};
CudaRenderer::CudaRenderer() = default;
CudaRenderer::~CudaRenderer() = default;

CudaScene CudaRenderer::upload(const Volume& volume, const Octree& tree) {
  scene_blob_layout(volume, tree); // the octree must cover the volume, as on a CUDA build
  unavailable();
}

Frame CudaRenderer::render(const CudaScene&, const Camera&, float, const RenderSettings&, CudaTimings*) {
  unavailable(); // no CudaScene can exist in this build
}

Frame CudaRenderer::render(const Volume&, const Octree& tree, const Camera& camera, float iso,
                           const RenderSettings& settings, CudaTimings*) {
  check_render_inputs(camera, iso, settings, tree.degree());
  unavailable();
}

Frame CudaRenderer::render(const LodReconstruction&, CudaChunkReconstructor&, const Camera&, float,
                           const RenderSettings&, CudaTimings*) {
  unavailable(); // no CudaChunkReconstructor can exist in this build
}

struct CudaSurfaceRenderer::Impl {};
CudaSurfaceRenderer::CudaSurfaceRenderer() = default;
CudaSurfaceRenderer::~CudaSurfaceRenderer() = default;

SurfaceFrame CudaSurfaceRenderer::render(const AlgebraicSurface&, const Camera& camera,
                                         const SurfaceSettings& settings, CudaTimings*) {
  check_surface_inputs(camera, settings);
  unavailable();
}

struct CudaChunkReconstructor::Impl {};
CudaChunkReconstructor::CudaChunkReconstructor(const WaveletHierarchy&) { unavailable(); }
CudaChunkReconstructor::~CudaChunkReconstructor() = default;
// No CudaChunkReconstructor can exist in this build.
bool CudaChunkReconstructor::holds(const LodReconstruction&) const { unavailable(); }
void CudaChunkReconstructor::reconstruct(const LodReconstruction&, int, const Work&) { unavailable(); }
void CudaChunkReconstructor::finish(const LodReconstruction&, std::vector<std::vector<float>>&) { unavailable(); }
const CudaLodTimings& CudaChunkReconstructor::timings() const { unavailable(); }
const LodSceneView* CudaChunkReconstructor::upload_view(const LodReconstruction&) { unavailable(); }
std::size_t CudaChunkReconstructor::device_bytes() const { unavailable(); }

} // namespace waveiso
