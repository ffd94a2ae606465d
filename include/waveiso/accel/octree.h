// Min/max octree for empty-space skipping (paper §3.4, DESIGN §5): pointer-free layout and view.
//
// The leaves tile cell space with b×b×b cells each (b = leaf_cells); the leaf grid is padded to
// a cube of 2^(levels-1) leaves per axis so that every level is a dense grid and a node's
// children are found by arithmetic. Nodes store a conservative [lo, hi] of the field over their
// region: the range of all coefficients that touch it (convex hull property). Padding nodes
// outside the volume hold the empty range [+inf, -inf] and are never entered.
//
//   nodes:  | level 0: 1 node | level 1: 8 | level 2: 64 | ... | leaf level: (2^(levels-1))^3 |
//            each level a dense grid, x fastest; level_offset[l] indexes its first node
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

  WAVEISO_HD int leaf_level() const { return levels - 1; }
  // Side of the padded domain in cells: b · 2^(levels-1).
  WAVEISO_HD int domain_cells() const { return leaf_cells << (levels - 1); }
  WAVEISO_HD const MinMax& node(int level, int i, int j, int k) const {
    const std::int64_t side = std::int64_t(1) << level;
    return nodes[level_offset[level] + (k * side + j) * side + i];
  }
};

} // namespace waveiso
