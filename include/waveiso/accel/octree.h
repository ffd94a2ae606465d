// Min/max octree for empty-space skipping (paper §3.4, DESIGN §5): pointer-free layout and view.
//
// The leaves tile cell space with b×b×b cells each (b = leaf_cells); the leaf grid is padded to
// a cube of 2^(levels-1) leaves per axis so that every level is a dense grid and a node's
// children are found by arithmetic. Nodes store a conservative [lo, hi] of the field over their
// region: the union of its cells' Bernstein coefficient ranges (convex hull property). Padding nodes
// outside the volume hold the empty range [+inf, -inf] and are never entered.
//
//   nodes:  | level 0: 1 node | level 1: 8 | level 2: 64 | ... | leaf level: (2^(levels-1))^3 |
//            each level a dense grid, x fastest; level_offset[l] indexes its first node
//
// Multiresolution scenes (wavelet hierarchy, DESIGN §6) add a `stop` byte per node: a non-zero
// one makes the node a leaf of the traversal although it may sit above the leaf level, and
// names the wavelet level it is rendered with (stop = level + 1). Depth δ has nodes of
// b·2^(levels-1-δ) level-0 cells; a level-l leaf sits at depth levels-1-l (b level-l cells) or
// deeper, down to the leaf level, where a coarse level's node is a fraction of one of its
// cells (src/cpu/lod_reconstruction.h). Without flags (nullptr) every leaf is at the leaf
// level, level 0.
#pragma once

#include <cstdint>

#include "waveiso/core/config.h"

namespace waveiso {

struct MinMax {
  float lo, hi;
  WAVEISO_HD constexpr bool contains(float v) const { return lo <= v && v <= hi; }
};
static_assert(sizeof(MinMax) == 8);

inline constexpr int kMaxOctreeLevels = 16;

struct OctreeView {
  const MinMax* nodes = nullptr;
  int levels = 0;     // leaf level is levels - 1
  int leaf_cells = 0; // b
  std::int64_t level_offset[kMaxOctreeLevels] = {};
  const std::uint8_t* stop = nullptr; // per node, same layout as nodes: 0 or level + 1; optional

  WAVEISO_HD std::int64_t node_index(int level, int i, int j, int k) const {
    const std::int64_t side = std::int64_t(1) << level;
    return level_offset[level] + (k * side + j) * side + i;
  }

  WAVEISO_HD int leaf_level() const { return levels - 1; }
  // Side of the padded domain in cells: b · 2^(levels-1).
  WAVEISO_HD int domain_cells() const { return leaf_cells << (levels - 1); }
  WAVEISO_HD const MinMax& node(int level, int i, int j, int k) const {
    return nodes[node_index(level, i, j, k)];
  }
  // Whether the traversal ends at this node (it is the leaf level, or a stop node).
  WAVEISO_HD bool is_leaf(int level, int i, int j, int k) const {
    return level == levels - 1 || (stop != nullptr && stop[node_index(level, i, j, k)] != 0);
  }
};

} // namespace waveiso
