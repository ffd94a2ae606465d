// The CUDA reconstruction kernels' bodies (wavelet/gather_job.h) run on the host, beam by beam
// and launch by launch as the kernels run them, behind LodReconstruction's ChunkReconstructor
// seam, against the CPU's own reconstruction: the same coefficients, bit for bit (both sum the
// same products in the same order), over a sequence of frames that exercises the incremental
// plan, a switch of executor (which must redo everything) and every degree. On a GPU,
// tests/cuda/test_cuda_wavelet.cpp checks the kernels themselves against the CPU.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "../../src/core/hierarchy_blob.h"
#include "../../src/core/wavelet_hierarchy.h"
#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/render.h"
#include "../wavelet_scene.h"
#include "waveiso/wavelet/gather_job.h"

namespace waveiso {
namespace {

// What CudaChunkReconstructor does, with host memory for device memory and loops for launches:
// the hierarchy as a blob (hierarchy_blob.h) copied to another address, as the upload does, and
// read only through that copy.
class HostBeamReconstructor final : public ChunkReconstructor {
 public:
  explicit HostBeamReconstructor(const WaveletHierarchy& h) : h_(h), level_(std::size_t(h.levels())) {
    for (int l = 0; l < h.levels(); ++l) {
      const LevelLayout& lay = h.layout(l);
      level_[std::size_t(l)].assign(std::size_t(lay.nodes(0)) * lay.nodes(1) * lay.nodes(2), 0.0f);
    }
    const std::vector<std::byte> packed = make_hierarchy_blob(h);
    blob_.assign(packed.size() / sizeof(double) + 1, 0.0); // the "device": aligned, another address
    std::memcpy(blob_.data(), packed.data(), packed.size());
    EXPECT_EQ(hierarchy_blob_problem(reinterpret_cast<const std::byte*>(blob_.data()), packed.size()), nullptr);
    view_ = hierarchy_view_at(hierarchy_blob_layout(h), blob_.data());
  }

  bool holds(const LodReconstruction& lod) const override { return owner_ == &lod; }

  void reconstruct(const LodReconstruction& lod, int l, const Work& work) override {
    if (work.empty()) return;
    const int k = h_.chunk();
    active_ = lod.active_flags(l + 1); // the upload
    std::vector<int> list;
    for (const auto& c : work) list.insert(list.end(), c.begin(), c.end());
    wavelet::GatherJob job = lod.gather_job(l); // the geometry; the pointers are this "device"'s
    job.src.coeff = l + 1 == h_.levels() ? view_.coarsest : level_[std::size_t(l) + 1].data();
    job.src.details = view_.details[l + 1];
    job.src.active = active_.data();
    job.fine = level_[std::size_t(l)].data();
    job.chunks = list.data();
    std::vector<float> scratch(work.size() * std::size_t(job.scratch_per_chunk), -1.0f);
    Pending p{l, list, std::vector<float>(work.size() * std::size_t(k) * k * k)};
    job.scratch = scratch.data();
    job.staging = p.values.data();
    const int n = int(work.size());
    auto launch = [&](auto beams, auto body) { // one block per chunk, its threads over the beams
      for (int w = 0; w < n; ++w) {
        wavelet::GatherSpan sp[3];
        wavelet::job_spans(job, w, sp);
        for (int beam = 0; beam < beams(sp); ++beam) body(job, w, sp, beam);
      }
    };
    launch([](const wavelet::GatherSpan(&sp)[3]) { return wavelet::z_beams(sp); }, wavelet::gather_z_beam);
    launch([](const wavelet::GatherSpan(&sp)[3]) { return wavelet::y_beams(sp); }, wavelet::gather_y_beam);
    launch([](const wavelet::GatherSpan(&sp)[3]) { return wavelet::x_beams(sp); }, wavelet::gather_x_beam);
    pending_.push_back(std::move(p));
  }

  void finish(const LodReconstruction& lod, std::vector<std::vector<float>>& coefficients) override {
    for (const Pending& p : pending_) {
      wavelet::unpack_chunks(lod.gather_job(p.level), p.chunks.data(), int(p.chunks.size() / 3), p.values.data(),
                             coefficients[std::size_t(p.level)].data());
      chunks_ += std::int64_t(p.chunks.size() / 3);
    }
    pending_.clear();
    owner_ = &lod;
  }

  std::int64_t chunks() const { return chunks_; }

 private:
  struct Pending {
    int level;
    std::vector<int> chunks;
    std::vector<float> values;
  };
  const WaveletHierarchy& h_;
  std::vector<double> blob_; // the hierarchy blob's copy
  HierarchyBlobView view_;
  std::vector<std::vector<float>> level_; // levels 0..L-1
  std::vector<std::uint8_t> active_;
  std::vector<Pending> pending_;
  const LodReconstruction* owner_ = nullptr;
  std::int64_t chunks_ = 0;
};

Volume bumpy_ball(int n) { return test::rippled_ball(n, {24.3, 22.9, 25.6}); }

// Bit for bit: the same coefficients, and so the same value bounds in the octree.
void expect_same_levels(const LodReconstruction& a, const LodReconstruction& b) {
  ASSERT_NO_FATAL_FAILURE(test::expect_same_reconstruction(a, b, 0.0f));
  const OctreeView& ta = a.view().level[0].tree;
  const OctreeView& tb = b.view().level[0].tree;
  for (std::int64_t i = 0; i < ta.node_count(); ++i) {
    ASSERT_EQ(ta.nodes[i].lo, tb.nodes[i].lo) << "octree node " << i;
    ASSERT_EQ(ta.nodes[i].hi, tb.nodes[i].hi) << "octree node " << i;
  }
}

class GatherJob : public ::testing::TestWithParam<int> {};

TEST_P(GatherJob, KernelBodiesEqualTheCpuReconstruction) {
  const int D = GetParam();
  const Volume v = bumpy_ball(50);
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  ThreadPool pool(2);
  LodReconstruction cpu(h, v, 4), beams(h, v, 4);
  HostBeamReconstructor device(h);
  const test::LodFrame steps[] = {
      {{-40, 10, 30}, 0.0f, true, "full resolution"},
      {{-40, 10, 30}, 0.03125f, true, "mixed levels"},
      {{-36, 16, 33}, 0.03125f, true, "after a small move (incremental)"},
      {{-20, 60, 30}, 0.05f, false, "a frame on the CPU"},
      {{-22, 58, 28}, 0.05f, true, "back on the device (stale: everything redone)"},
  };
  for (const test::LodFrame& s : steps) {
    SCOPED_TRACE(s.name);
    const LodStats a = cpu.update(s.eye, 20.0f, s.epsilon, pool);
    const std::int64_t before = device.chunks();
    const LodStats b = beams.update(s.eye, 20.0f, s.epsilon, pool, s.on_device ? &device : nullptr);
    EXPECT_EQ(a.chunks_active, b.chunks_active) << s.name;
    EXPECT_EQ(a.chunks_valid, b.chunks_valid) << s.name;
    if (s.on_device) {
      EXPECT_EQ(device.chunks() - before, b.chunks_reconstructed) << s.name;
    }
    if (s.epsilon > 0.0f) {
      EXPECT_LT(b.chunks_active, b.chunks_total) << s.name << ": no mixed levels";
    }
    if (&s == &steps[4]) {
      EXPECT_EQ(b.chunks_reconstructed, b.chunks_valid) << s.name;
    }
    expect_same_levels(cpu, beams);
  }
  // Nothing changed: nothing is redone.
  const LodStats again = beams.update(steps[4].eye, 20.0f, steps[4].epsilon, pool, &device);
  EXPECT_EQ(again.chunks_reconstructed, 0);
}

INSTANTIATE_TEST_SUITE_P(Degrees, GatherJob, ::testing::Values(1, 2, 3));

} // namespace
} // namespace waveiso
