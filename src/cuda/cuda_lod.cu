// CudaChunkReconstructor: the hierarchy on the device as one blob (src/core/hierarchy_blob.h),
// every finer level's coefficients beside it, the gather kernels per level
// (wavelet_kernels.cuh), and the reconstructed chunks back to the host.
#include <algorithm>
#include <string>
#include <vector>

#include "../core/hierarchy_blob.h"
#include "cuda_lod.h"
#include "device_memory.h"
#include "host_timing.h"
#include "wavelet_kernels.cuh"

namespace waveiso {

using cuda::check;
using cuda::Clock;
using cuda::ms_since;

namespace {
// Chunks per launch: bounds the scratch (about 15 KB per chunk at k = 8, D = 3).
constexpr std::size_t kMaxBatch = 8192;

template <class T>
void upload(cuda::DeviceMemory& dst, const T* src, std::size_t count, const char* what) {
  if (dst.bytes() < count * sizeof(T)) dst = cuda::DeviceMemory(count * sizeof(T));
  if (count) check(cudaMemcpy(dst.get(), src, count * sizeof(T), cudaMemcpyHostToDevice), what);
}
} // namespace

struct CudaChunkReconstructor::Impl {
  const WaveletHierarchy* h = nullptr;
  cuda::DeviceMemory hierarchy;    // the blob: coarsest level and every level's details
  HierarchyBlobView blob;          // read at its device address
  std::vector<cuda::DeviceMemory> coeff, active; // [level]: levels 0..L-1 reconstructed, flags 1..L
  cuda::DeviceMemory chunks, scratch, staging, tree_nodes, tree_stop, view;
  cuda::Event start, stop;
  // Level l's coefficients on the device: reconstructed, or the coarsest level in the blob.
  const float* level(int l) const { return l == h->levels() ? blob.coarsest : coeff[std::size_t(l)].get<float>(); }
  float* fine_level(int l) { return coeff[std::size_t(l)].get<float>(); }
  const LodReconstruction* owner = nullptr; // whose previous frame the levels hold
  struct Pending {
    int level;
    std::vector<int> chunks;   // the work list, 3 ints per chunk
    std::vector<float> values; // k³ per chunk
  };
  std::vector<Pending> pending;
  CudaLodTimings timings;
};

CudaChunkReconstructor::CudaChunkReconstructor(const WaveletHierarchy& h) {
  cuda::require_device();
  impl_ = std::make_unique<Impl>(); // its events need the device
  Impl& m = *impl_;
  m.h = &h;
  const int L = h.levels();
  // The blob straight into device memory, section by section from the hierarchy's own storage
  // (a host copy of it would double the host memory of the upload).
  const HierarchyBlobHeader layout = hierarchy_blob_layout(h);
  m.hierarchy = cuda::DeviceMemory(layout.bytes);
  auto* dst = m.hierarchy.get<std::byte>();
  check(cudaMemset(dst, 0, layout.bytes), "cudaMemset (wavelet hierarchy)");
  check(cudaMemcpy(dst, &layout, sizeof layout, cudaMemcpyHostToDevice), "cudaMemcpy (hierarchy header)");
  for (const HierarchyBlobSection& s : hierarchy_blob_sections(h, layout))
    check(cudaMemcpy(dst + s.offset, s.source, s.bytes, cudaMemcpyHostToDevice), "cudaMemcpy (wavelet hierarchy)");
  m.blob = hierarchy_view_at(layout, dst);
  m.coeff.resize(std::size_t(L));
  m.active.resize(std::size_t(L) + 1);
  for (int l = 0; l < L; ++l) {
    const LevelLayout& lay = h.layout(l);
    const std::size_t nodes = std::size_t(lay.nodes(0)) * lay.nodes(1) * lay.nodes(2);
    m.coeff[std::size_t(l)] = cuda::DeviceMemory(nodes * sizeof(float));
    check(cudaMemset(m.coeff[std::size_t(l)].get(), 0, nodes * sizeof(float)), "cudaMemset (level)");
  }
  for (int l = 1; l <= L; ++l) m.active[std::size_t(l)] = cuda::DeviceMemory(std::size_t(h.layout(l).chunk_count()));
}

CudaChunkReconstructor::~CudaChunkReconstructor() = default;

bool CudaChunkReconstructor::holds(const LodReconstruction& lod) const { return impl_->owner == &lod; }
const CudaLodTimings& CudaChunkReconstructor::timings() const { return impl_->timings; }

std::size_t CudaChunkReconstructor::device_bytes() const {
  std::size_t bytes = impl_->hierarchy.bytes() + impl_->chunks.bytes() + impl_->scratch.bytes();
  bytes += impl_->staging.bytes() + impl_->tree_nodes.bytes() + impl_->tree_stop.bytes() + impl_->view.bytes();
  for (const auto* v : {&impl_->coeff, &impl_->active})
    for (const auto& d : *v) bytes += d.bytes();
  return bytes;
}

void CudaChunkReconstructor::reconstruct(const LodReconstruction& lod, int l, const Work& work) {
  Impl& m = *impl_;
  if (&lod.hierarchy() != m.h)
    throw std::invalid_argument("CUDA reconstruction: the LodReconstruction is of another hierarchy");
  if (m.pending.empty()) m.timings = {};
  if (work.empty()) return;
  const WaveletHierarchy& h = *m.h;
  const int k = h.chunk();
  const std::int64_t k3 = std::int64_t(k) * k * k;

  // A frame cut short (a CUDA error, no memory) leaves the device levels part-updated: forget
  // them, so that the next frame reconstructs from scratch (LodReconstruction::update asks
  // holds()) rather than on top of them, and drop this frame's pending chunks.
  try {
    auto t0 = Clock::now();
    const std::vector<std::uint8_t>& flags = lod.active_flags(l + 1);
    upload(m.active[std::size_t(l) + 1], flags.data(), flags.size(), "cudaMemcpy (active flags)");
    std::vector<int> list(work.size() * 3);
    for (std::size_t w = 0; w < work.size(); ++w)
      for (int a = 0; a < 3; ++a) list[3 * w + std::size_t(a)] = work[w][std::size_t(a)];
    upload(m.chunks, list.data(), list.size(), "cudaMemcpy (work list)");
    m.timings.transfer_ms += ms_since(t0);

    wavelet::GatherJob job = lod.gather_job(l); // the geometry; the pointers are the device's
    job.src.coeff = m.level(l + 1);
    job.src.details = m.blob.details[l + 1];
    job.src.active = m.active[std::size_t(l) + 1].get<std::uint8_t>();
    job.fine = m.fine_level(l);
    const std::size_t batch = std::min(work.size(), kMaxBatch);
    if (m.scratch.bytes() < batch * std::size_t(job.scratch_per_chunk) * sizeof(float))
      m.scratch = cuda::DeviceMemory(batch * std::size_t(job.scratch_per_chunk) * sizeof(float));
    if (m.staging.bytes() < work.size() * std::size_t(k3) * sizeof(float))
      m.staging = cuda::DeviceMemory(work.size() * std::size_t(k3) * sizeof(float));
    job.scratch = m.scratch.get<float>();

    const dim3 threads(static_cast<unsigned>(k), static_cast<unsigned>(k));
    check(cudaEventRecord(m.start.get()), "cudaEventRecord");
    for (std::size_t first = 0; first < work.size(); first += batch) {
      const unsigned n = unsigned(std::min(batch, work.size() - first));
      job.chunks = m.chunks.get<int>() + 3 * first;
      job.staging = m.staging.get<float>() + first * std::size_t(k3);
      cuda::gather_z<<<n, threads>>>(job);
      cuda::gather_y<<<n, threads>>>(job);
      cuda::gather_x<<<n, threads>>>(job);
      m.timings.launches += 3;
    }
    check(cudaGetLastError(), "gather kernels (launch)");
    check(cudaEventRecord(m.stop.get()), "cudaEventRecord");
    check(cudaEventSynchronize(m.stop.get()), "gather kernels");
    float kernel_ms = 0;
    check(cudaEventElapsedTime(&kernel_ms, m.start.get(), m.stop.get()), "cudaEventElapsedTime");
    m.timings.kernel_ms += kernel_ms;

    t0 = Clock::now();
    Impl::Pending p{l, std::move(list), std::vector<float>(work.size() * std::size_t(k3))};
    check(cudaMemcpy(p.values.data(), m.staging.get(), p.values.size() * sizeof(float), cudaMemcpyDeviceToHost),
          "cudaMemcpy (reconstructed chunks)");
    m.timings.transfer_ms += ms_since(t0);
    m.pending.push_back(std::move(p));
  } catch (...) {
    m.pending.clear();
    m.owner = nullptr;
    throw;
  }
}

void CudaChunkReconstructor::finish(const LodReconstruction& lod, std::vector<std::vector<float>>& coefficients) {
  Impl& m = *impl_;
  if (m.pending.empty()) m.timings = {};
  for (const Impl::Pending& p : m.pending)
    wavelet::unpack_chunks(lod.gather_job(p.level), p.chunks.data(), int(p.chunks.size() / 3), p.values.data(),
                           coefficients[std::size_t(p.level)].data());
  m.pending.clear();
  m.owner = &lod;
}

const LodSceneView* CudaChunkReconstructor::upload_view(const LodReconstruction& lod) {
  Impl& m = *impl_;
  if (!holds(lod)) throw std::invalid_argument("CUDA multiresolution view: this reconstructor holds another scene");
  LodSceneView v = lod.view();
  for (int l = 0; l < v.levels; ++l) { // the same offset into the device's copy of each level
    const float* host = lod.coefficients(l).data();
    v.level[l].grid.data = m.level(l) + (v.level[l].grid.data - host);
  }
  OctreeView& t = v.level[0].tree;
  const std::size_t nodes = std::size_t(t.node_count());
  upload(m.tree_nodes, t.nodes, nodes, "cudaMemcpy (octree)");
  upload(m.tree_stop, t.stop, nodes, "cudaMemcpy (octree stop flags)");
  t.nodes = m.tree_nodes.get<MinMax>();
  t.stop = m.tree_stop.get<std::uint8_t>();
  upload(m.view, &v, 1, "cudaMemcpy (multiresolution view)");
  return m.view.get<LodSceneView>();
}

} // namespace waveiso
