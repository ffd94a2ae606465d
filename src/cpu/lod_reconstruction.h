// View-dependent reconstruction of a wavelet hierarchy, frame by frame (paper §3.5, DESIGN §6).
//
// Each frame:
//  1. Activation, coarse to fine. Chunk c of level l (its details refine level l-1) is active
//     when its parent chunk is (or l is the coarsest level), its activation range holds the
//     isovalue, and s / dist > ε (s: the diameter of a level-l node, dist: eye to the chunk's
//     centre; the paper's rule). ε = 0
//     means full resolution: every chunk is active, and the frame equals the plain renderer's.
//  2. What must be reconstructed. A level-(l-1) chunk is needed when it holds coefficients of a
//     traversal node of level l (step 4: b level-l cells, 2b level-(l-1) ones) that an active
//     chunk's details reach: every such node then has all of its finer coefficients. Then
//     upwards, a reconstructed chunk needs the coarser chunks its gather reads.
//  3. Reconstruction, coarse to fine: each needed chunk gathers, separably along x, y and z,
//     the coarser level's coefficients and the details of active chunks (zero elsewhere): the
//     mixed field is one spline, continuous across every chunk and level boundary. A chunk is
//     redone only when it was not valid before or its inputs changed (incremental).
//  4. The traversal octree: a node of b level-l cells is rendered at level l when all of its
//     cells' coefficients are reconstructed at level l but not at level l-1. By step 2 no active
//     wavelet of level l reaches a node whose level l-1 is incomplete, nor (their parents being
//     active) any finer one, so the level-l spline is the mixed field there (DESIGN §6).
//     Such a node is split, at level l, while its range holds the isovalue, down to the tree's
//     leaf depth (a part of one level-l cell at coarse levels): with only the node's b level-l
//     cells to skip by, a coarse frame steps through a shell of cells many voxels thick around
//     the surface. Min/max come from the reconstructed
//     coefficients (subdivided to the node inside a cell): they bound the field rendered.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "../core/volume.h"
#include "../core/wavelet_hierarchy.h"
#include "thread_pool.h"
#include "waveiso/render/trace_lod.h"
#include "waveiso/wavelet/gather_job.h"

namespace waveiso {

struct LodStats {
  double reconstruct_ms = 0;        // steps 1-4
  std::int64_t chunks_total = 0;    // detail chunks of all levels
  std::int64_t chunks_active = 0;
  std::int64_t chunks_reconstructed = 0; // redone this frame (the rest were kept)
  std::int64_t chunks_valid = 0;         // reconstructed chunks in use this frame
};

class LodReconstruction;

// Where step 3 runs. Without one, update() reconstructs on the host's thread pool; a backend
// that implements this (the CUDA kernels, src/cuda/cuda_lod.h) runs the same gathers
// (wavelet/gather.h) elsewhere and must leave the chunks' values in the host's coefficients by
// the time finish() returns, because step 4's min/max are computed from them.
class ChunkReconstructor {
 public:
  using Work = std::vector<std::array<int, 3>>;
  virtual ~ChunkReconstructor() = default;
  // Whether this reconstructor's own copy of the levels is `lod`'s of the previous frame (else
  // update() redoes every chunk).
  virtual bool holds(const LodReconstruction& lod) const = 0;
  // Level `level`'s chunks `work`, coarse to fine: level + 1 is complete, and lod's active flags
  // are this frame's.
  virtual void reconstruct(const LodReconstruction& lod, int level, const Work& work) = 0;
  // After the last level: the values of every chunk given since the last finish() into
  // `coefficients` ([level], the layout of LodReconstruction::coefficients()).
  virtual void finish(const LodReconstruction& lod, std::vector<std::vector<float>>& coefficients) = 0;
};

class LodReconstruction {
 public:
  // The default b of the traversal octree. Not the plain octree's 2 (core/octree.h): at b = 2
  // lod_bench found the update after a 2° camera move (mostly node ranges) 5× the work, more
  // than the frame gained (the foot at ε = 0: 87 against 16 ms, for a frame 8 ms faster;
  // BENCHMARKS.md, Table 3, "Leaves of 2³ cells").
  static constexpr int kDefaultLeafCells = 4;

  // The hierarchy and volume must outlive this object. leaf_cells: b of the traversal octree.
  LodReconstruction(const WaveletHierarchy& hierarchy, const Volume& volume, int leaf_cells);

  // Throws std::invalid_argument for ε < 0 or NaN, or a non-finite isovalue or eye. Step 3 runs
  // on `device` when given (see ChunkReconstructor), else on the pool.
  LodStats update(Vec3<double> eye, float iso, float epsilon, ThreadPool& pool,
                  ChunkReconstructor* device = nullptr);

  LodSceneView view() const;
  const WaveletHierarchy& hierarchy() const { return *h_; }
  const Volume& volume() const { return *volume_; }
  // Level l's coefficients (node window of the hierarchy's layout, x fastest); meaningful in
  // the chunks that chunk_valid() reports.
  const std::vector<float>& coefficients(int level) const { return coeff_[static_cast<std::size_t>(level)]; }
  bool chunk_valid(int level, std::int64_t chunk) const { return valid_[static_cast<std::size_t>(level)][static_cast<std::size_t>(chunk)] != 0; }
  bool chunk_active(int level, std::int64_t chunk) const { return active_[static_cast<std::size_t>(level)][static_cast<std::size_t>(chunk)] != 0; }
  // This frame's activation of level l >= 1, one flag per chunk.
  const std::vector<std::uint8_t>& active_flags(int level) const { return active_[static_cast<std::size_t>(level)]; }
  const wavelet::SynthesisTaps<float>& taps() const { return taps_; }
  // The geometry of level l's gathers from level l+1 (wavelet/gather_job.h), its source pointing
  // at this object's host buffers and this frame's flags; no work list, scratch or output yet.
  // Another executor keeps the geometry and points the rest at its own copies.
  wavelet::GatherJob gather_job(int level) const;
  // Where the last update()'s step 3 ran (nullptr: on the host).
  const ChunkReconstructor* device() const { return last_device_; }
  std::size_t memory_bytes() const;

 private:
  using Flags = std::vector<std::uint8_t>;
  struct Box {
    int lo[3], hi[3];
  };

  void activate(Vec3<double> eye, float iso, float epsilon);
  void mark_needed();
  Box gather_chunks(int fine_level, const int (&chunk)[3]) const; // level fine_level+1 chunks
  bool any(const Flags& f, int level, const Box& b) const;
  void mark(Flags& f, int level, Box b);
  void reconstruct_chunk(int level, const int (&chunk)[3]);
  void update_tree(float iso, ThreadPool& pool);

  const WaveletHierarchy* h_;
  const Volume* volume_;
  int degree_, levels_, k_, b_;
  wavelet::SynthesisTaps<float> taps_;
  std::vector<std::vector<float>> coeff_;  // [level]
  std::vector<Flags> valid_, was_valid_, recomputed_, active_, was_active_; // [level][chunk]
  bool first_ = true;
  const ChunkReconstructor* last_device_ = nullptr; // of the previous frame
  // traversal octree
  OctreeView tree_;                 // its layout (accel/octree.h); the nodes and flags below

  std::vector<MinMax> nodes_, own_; // what the walk reads; a level's range over the node itself
  std::vector<int> deepest_;          // [level]: the deepest depth its nodes may be split to
  Flags stop_, state_, level_, cached_; // cached_: level + 1 whose range own_ holds, or 0
};

} // namespace waveiso
