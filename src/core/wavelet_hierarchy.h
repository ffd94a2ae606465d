// The B-spline wavelet hierarchy of a volume (paper §3.5, DESIGN §6): the coarsest level's
// coefficients plus, for every level, the detail coefficients that refine it, stored in chunks.
//
// Levels. Level 0 is the volume (its samples are the coefficients, DESIGN §1); level l+1 is one
// analysis step of level l (wavelet_transform.h). Level l's node m sits at level-0 index 2^l·m
// (odd degree) or 2^l·m + (2^l - 1)/2 (even degree), so its cells are the level-0 cells scaled
// by 2^l: cell space y_l = y_0 / 2^l for every degree, and a level-(l+1) cell is exactly 2×2×2
// level-l cells. Each level stores the nodes [-kWaveletMargin, hi_l] per axis.
//
// Chunks. The nodes of a level are grouped in chunks of k×k×k (k = 8 by default, the paper's
// choice): chunk c of an axis holds the nodes [(c-1)·k, c·k), so node 0 starts chunk 1 and the
// chunks of consecutive levels nest (the k nodes of a chunk map onto k/2 nodes of exactly one
// parent chunk). The details of level l (the 7 high-pass subbands of the step l-1 -> l, which
// live on level-l nodes) are stored chunk by chunk, contiguous per chunk: the unit that
// view-dependent reconstruction activates, and that an out-of-core store would page in.
//
// Memory: float32 details, 7 per node of every level >= 1 (about 7/8 · 8/7 = 1 value per
// voxel, plus the chunk padding at the edges), the float32 coarsest level and one activation
// range per chunk; the analysis itself runs in double.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "volume.h"
#include "wavelet_transform.h"
#include "waveiso/accel/octree.h"
#include "waveiso/wavelet/gather.h"

namespace waveiso {

inline constexpr int kMaxWaveletLevels = 10;

struct LevelLayout {
  int hi[3];     // last stored node per axis (the first is -kWaveletMargin)
  int chunks[3]; // chunks per axis
  int cells[3];  // cells of this level covering the volume's box (cell space y_l = y_0 / 2^l)

  int nodes(int axis) const { return hi[axis] + kWaveletMargin + 1; }
  std::int64_t chunk_count() const { return std::int64_t(chunks[0]) * chunks[1] * chunks[2]; }
  std::int64_t chunk_index(int cx, int cy, int cz) const {
    return (std::int64_t(cz) * chunks[1] + cy) * chunks[0] + cx;
  }
};

class WaveletHierarchy {
 public:
  static constexpr int kDefaultChunk = 8;
  // Even, so that a chunk's nodes map onto whole nodes of one parent chunk; at least the
  // margin, so that chunk 0 holds the nodes -kWaveletMargin..-1 stored below node 0.
  static constexpr int kMinChunk = kWaveletMargin;
  static constexpr int kMaxChunk = 32;
  static constexpr bool chunk_size_ok(int chunk) { return chunk >= kMinChunk && chunk <= kMaxChunk && chunk % 2 == 0; }
  static constexpr int kDetailBands = wavelet::kDetailBands;

  // The most levels a volume of these sizes allows: the coarsest level keeps at least two real
  // nodes per step of the longest axis (2^levels <= n_max - 1), and at most kMaxWaveletLevels.
  static int max_levels(const int (&n)[3]);
  // Until the coarsest level is about one chunk: 2^levels ≈ (n_max - 1) / chunk.
  static int default_levels(const int (&n)[3], int chunk);

  // Throws std::invalid_argument for a degree outside 1..3, levels outside 0..max_levels, or a
  // chunk size that is not chunk_size_ok.
  static WaveletHierarchy build(const Volume& volume, int degree, int levels,
                                int chunk = kDefaultChunk);

  int degree() const { return degree_; }
  int levels() const { return levels_; }
  int chunk() const { return chunk_; }
  const LevelLayout& layout(int level) const { return layout_[static_cast<std::size_t>(level)]; }
  int chunk_of(int node) const { return wavelet::chunk_of(node, chunk_); }

  // Level `levels()`: dense over its node window, x fastest.
  const std::vector<float>& coarsest() const { return coarsest_; }
  // Level l in 1..levels(): chunk `chunk`'s k^3 nodes × 7 bands (node x fastest, band 1..7 at
  // offset band - 1); nodes outside the level's window hold zeros.
  const float* details(int level, std::int64_t chunk) const {
    return details_[static_cast<std::size_t>(level)].data() +
           chunk * std::int64_t(chunk_) * chunk_ * chunk_ * kDetailBands;
  }
  // Level l in 1..levels(): a range of the field near chunk `chunk`, at full resolution and at
  // level l, for deciding whether the chunk's details can matter for an isovalue.
  MinMax activation_range(int level, std::int64_t chunk) const {
    return ranges_[static_cast<std::size_t>(level)][static_cast<std::size_t>(chunk)];
  }

  std::size_t memory_bytes() const;
  double build_ms() const { return build_ms_; }

 private:
  WaveletHierarchy() = default;
  int degree_ = 0, levels_ = 0, chunk_ = 0;
  std::vector<LevelLayout> layout_;              // levels + 1
  std::vector<float> coarsest_;
  std::vector<std::vector<float>> details_;      // [level], level 0 empty
  std::vector<std::vector<MinMax>> ranges_;      // [level], level 0 empty
  double build_ms_ = 0;
};

} // namespace waveiso
