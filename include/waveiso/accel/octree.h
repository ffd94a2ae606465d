// Min/max octree for empty-space skipping (paper §3.4, DESIGN §5): pointer-free layout and view.
//
// The leaves tile cell space with b×b×b cells each (b = leaf_cells). The traversal sees a cubic
// domain of 2^(levels-1) leaves per axis, so that a node's children are found by arithmetic,
// but only the nodes over the volume's cells are stored: level l is a dense grid of
// ceil(leaves / 2^(levels-1-l)) nodes per axis (`leaves` being the leaf level's), and the
// nodes of the cube beyond it hold nothing (holds() is false there) and are never entered.
// A long, thin volume thus costs memory in proportion to its cells, not to the cube of its
// longest side. Nodes store a conservative [lo, hi] of the field over their region: the union of
// its cells' Bernstein coefficient ranges (convex hull property).
//
//   nodes:  | level 0: 1 node | level 1: up to 8 | level 2: up to 64 | ... | leaf level: leaves |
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
#include <stdexcept>
#include <string>

#include "waveiso/core/config.h"

namespace waveiso {

struct MinMax {
  float lo, hi;
  WAVEISO_HD constexpr bool contains(float v) const { return lo <= v && v <= hi; }
};
static_assert(sizeof(MinMax) == 8);

inline constexpr int kMaxOctreeLevels = 16;
inline constexpr int kMaxLeafCells = 64; // an octree leaf is 1..kMaxLeafCells cells per side

struct OctreeView {
  const MinMax* nodes = nullptr;
  int levels = 0;     // leaf level is levels - 1
  int leaf_cells = 0; // b
  int leaves[3] = {}; // leaf nodes per axis: those over the volume's cells
  std::int64_t level_offset[kMaxOctreeLevels] = {};
  const std::uint8_t* stop = nullptr; // per node, same layout as nodes: 0 or level + 1; optional

  // Nodes per axis at `level` (a of 0, 1, 2): those over some of the volume's cells.
  WAVEISO_HD int level_nodes(int level, int a) const { return ((leaves[a] - 1) >> (levels - 1 - level)) + 1; }
  WAVEISO_HD std::int64_t level_size(int level) const {
    return std::int64_t(level_nodes(level, 0)) * level_nodes(level, 1) * level_nodes(level, 2);
  }
  WAVEISO_HD std::int64_t node_count() const { return level_offset[levels - 1] + level_size(levels - 1); }
  // Node (i, j, k) of `level`, for one that is stored (in_grid).
  WAVEISO_HD std::int64_t node_index(int level, int i, int j, int k) const {
    return level_offset[level] + (std::int64_t(k) * level_nodes(level, 1) + j) * level_nodes(level, 0) + i;
  }
  // Whether node (i, j, k) of the cubic domain's `level` (indices >= 0) is stored.
  WAVEISO_HD bool in_grid(int level, int i, int j, int k) const {
    const int s = levels - 1 - level;
    return i <= (leaves[0] - 1) >> s && j <= (leaves[1] - 1) >> s && k <= (leaves[2] - 1) >> s;
  }
  // Whether the node's range holds v: false for the nodes beyond the grid, which hold nothing.
  WAVEISO_HD bool holds(int level, int i, int j, int k, float v) const {
    return in_grid(level, i, j, k) && node(level, i, j, k).contains(v);
  }

  WAVEISO_HD int leaf_level() const { return levels - 1; }
  // Side of the cubic domain in cells: b · 2^(levels-1).
  WAVEISO_HD int domain_cells() const { return leaf_cells << (levels - 1); }
  WAVEISO_HD const MinMax& node(int level, int i, int j, int k) const {
    return nodes[node_index(level, i, j, k)];
  }
  // Whether the traversal ends at this stored node (it is the leaf level, or a stop node).
  WAVEISO_HD bool is_leaf(int level, int i, int j, int k) const {
    return level == levels - 1 || (stop != nullptr && stop[node_index(level, i, j, k)] != 0);
  }
};

// The fewest levels whose cubic domain (b · 2^(levels-1) cells a side) holds `cells` per axis;
// more than kMaxOctreeLevels where no octree does.
inline int octree_levels_for(const int (&cells)[3], int b) {
  int levels = 1;
  for (int a = 0; a < 3; ++a)
    while (levels <= kMaxOctreeLevels && (std::int64_t(b) << (levels - 1)) < cells[a]) ++levels;
  return levels;
}

// The layout of an octree of `levels` levels (at least octree_levels_for) with leaves of b
// cells over `cells` per axis: levels, leaf_cells, leaves and level_offset of the view (nodes
// and stop are the caller's). Returns the node count. Throws where no octree is that deep
// (octree_levels_for says so of a volume wider than 2^15·b cells).
inline std::int64_t lay_out_octree(OctreeView& v, const int (&cells)[3], int b, int levels) {
  if (levels > kMaxOctreeLevels)
    throw std::invalid_argument("volume too large for the octree: it needs more than " +
                                std::to_string(kMaxOctreeLevels) + " levels of " + std::to_string(b) + "-cell leaves");
  v.levels = levels;
  v.leaf_cells = b;
  for (int a = 0; a < 3; ++a) v.leaves[a] = (cells[a] + b - 1) / b;
  std::int64_t n = 0;
  for (int l = 0; l < levels; ++l) {
    v.level_offset[l] = n;
    n += v.level_size(l);
  }
  return n;
}

} // namespace waveiso
