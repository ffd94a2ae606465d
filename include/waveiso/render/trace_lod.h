// The first hit of one ray in a multiresolution scene (paper §3.5, DESIGN §6): the mixed-level
// field that view-dependent wavelet reconstruction leaves behind.
//
// The scene is one SceneView per wavelet level, all in nested cell spaces (y_l = y_0 / 2^l,
// src/core/wavelet_hierarchy.h), and one octree over level 0 whose stop nodes say where each
// level is rendered (accel/octree.h): a stop node holds the level it renders (stop = level + 1)
// at any depth from its level's own one (b cells of that level) down to the leaf depth, where
// a coarse level's node may be a fraction of one of its cells. The walk is the
// single-resolution one (trace.h) with one change per leaf: the ray is scaled into the leaf's
// level, which leaves the ray parameter t unchanged (and the scaling by 2^-l is exact in
// float), so depth, the root finders' cell-local accuracy and the sampling grid are the same
// at every level. Where levels meet, their fields agree (the reconstruction makes them one
// continuous spline), so crossing from one level to the next loses nothing.
#pragma once

#include "waveiso/render/trace.h"

namespace waveiso {

inline constexpr int kMaxLodLevels = 11; // wavelet levels + 1

struct LodSceneView {
  // level[l]: the grid of level l's coefficients, its cell count, and leaf_cells = b; level[0]
  // also holds the traversal octree (with stop flags) and the volume's sample count (the box).
  SceneView level[kMaxLodLevels];
  int levels = 1;
};

// The octree a scene's rays walk (and screen blocks are culled by, accel/ray_cone.h).
WAVEISO_HD inline const OctreeView& octree_of(const SceneView& s) { return s.tree; }
WAVEISO_HD inline const OctreeView& octree_of(const LodSceneView& s) { return s.level[0].tree; }

namespace detail {

// The level-l cells [lo, hi] under node q at `depth` of the multiresolution octree (of level
// cell counts `cells`): node boundaries fall on level-l cell boundaries or inside cells, so a
// node smaller than a cell gives that one cell. False where the node lies beyond the cells.
WAVEISO_HD inline bool lod_node_cells(const OctreeView& tree, int depth, const int (&q)[3], int l,
                                      const int (&cells)[3], int (&lo)[3], int (&hi)[3]) {
  const int side = tree.leaf_cells << (tree.levels - 1 - depth); // level-0 cells per node side
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    lo[a] = (q[a] * side) >> l;
    hi[a] = ((q[a] + 1) * side - 1) >> l;
    if (hi[a] > cells[a] - 1) hi[a] = cells[a] - 1;
    inside = inside && lo[a] <= hi[a];
  }
  return inside;
}

// The level a leaf of the multiresolution octree renders (its stop node) and the leaf's cells
// [lo, hi] of that level (lod_node_cells). Every leaf the walk yields has a stop byte: a
// leaf-level node without one lies under a stop node, where the walk ends, or is rendered at no
// level and has an empty range (LodReconstruction::update), which holds no isovalue.
WAVEISO_HD inline int lod_leaf_cells(const LodSceneView& s, const int (&leaf)[3], int depth, int (&lo)[3], int (&hi)[3]) {
  const OctreeView& tree = s.level[0].tree;
  const int l = int(tree.stop[tree.node_index(depth, leaf[0], leaf[1], leaf[2])]) - 1;
  lod_node_cells(tree, depth, leaf, l, s.level[l].cells, lo, hi);
  return l;
}

// Whether a level-l leaf's cells [lo, hi] are one coarse cell that the leaf may be a part of.
// Level-0 leaves are never parts of a cell: they are walked as in a single-resolution frame,
// even where one holds a single cell, so that their cells and segments are the same as there
// (ray packets rely on it: src/cpu/ray_packet.h).
WAVEISO_HD inline bool part_of_cell(int l, const int (&lo)[3], const int (&hi)[3]) {
  return l > 0 && lo[0] == hi[0] && lo[1] == hi[1] && lo[2] == hi[2];
}

// leaf_fn(scene_of_level, level, lo, hi, o_l, d_l, enter, exit) for each leaf in ray order (from
// `leaves` where that list serves the ray: accel/leaf_list.h):
// the leaf's cells [lo, hi] of its level (lod_leaf_cells; the ray's [enter, exit] then covers
// only the leaf's part of a cell larger than it) and the ray in that level's cell space; stops
// when leaf_fn returns true.
template <class LeafFn>
WAVEISO_HD inline bool for_each_lod_leaf(const LodSceneView& s, const LeafList* leaves, Vec3<float> o,
                                         Vec3<float> d, float t_min, float t_max, float iso, LeafFn&& leaf_fn) {
  return traverse_leaves(s.level[0].tree, leaves, o, d, t_min, t_max, iso, [&](const int (&leaf)[3], int depth, float enter, float exit) {
    int lo[3], hi[3];
    const int l = lod_leaf_cells(s, leaf, depth, lo, hi);
    const float scale = ldexpf(1.0f, -l);
    return leaf_fn(s.level[l], l, lo, hi, scale * o, scale * d, enter, exit);
  });
}

// One ray's exact first hit over the leaves of its multiresolution walk, given to leaf() in ray
// order and closed by finish(): trace_first_hit's steps, kept in an object so that a ray which
// a packet walked part of the way goes on alone from where it was (src/cpu/ray_packet.h).
//
// Consecutive leaves in one coarse cell (its parts) are composed once, over the ray's piece
// from the first one's entry to the last one's exit: the parts between them that the walk
// skipped hold no root, so the first root is the same, for one composition instead of one per
// part. A ray meets a cell in one interval, so no other leaf of positive length comes between
// (a zero-length one may, where the walk yields it: accel/leaf_list.h).
template <class CellMethod>
struct LodRay {
  const LodSceneView& s;
  const CellMethod& method;
  Vec3<float> o, d; // level 0's cell space
  float iso;
  RayHit hit{};
  // the piece not composed yet: its level (-1: none), cell and [piece_a, piece_b]
  int piece_level = -1;
  int piece[3] = {0, 0, 0};
  float piece_a = 0.0f, piece_b = 0.0f;

  // The leaf's cells [lo, hi] of level l (lod_leaf_cells), for t in [ta, tb]: true at a hit.
  WAVEISO_HD bool leaf(int l, const int (&lo)[3], const int (&hi)[3], float ta, float tb) {
    const bool part = part_of_cell(l, lo, hi);
    if (part && l == piece_level && lo[0] == piece[0] && lo[1] == piece[1] && lo[2] == piece[2]) {
      piece_b = tb;
      return false;
    }
    if (compose_piece()) return true;
    if (part) {
      piece_level = l;
      for (int a = 0; a < 3; ++a) piece[a] = lo[a];
      piece_a = ta;
      piece_b = tb;
      return false;
    }
    const float scale = ldexpf(1.0f, -l);
    const Vec3<float> ol = scale * o, dl = scale * d;
    LeafCellWalker cells(lo, hi, s.level[0].tree.domain_cells() >> l, ol, dl, ta, tb);
    int c[3];
    float a, b;
    while (cells.next_cell(c, a, b))
      if (method.cell(s.level[l], c, ol, dl, a, b, iso, hit)) {
        hit.level = l;
        return true;
      }
    return false;
  }

  // The walk ended without a hit in its leaves: the pending piece, if any.
  WAVEISO_HD void finish() { compose_piece(); }

 private:
  WAVEISO_HD bool compose_piece() {
    if (piece_level < 0) return false;
    const int l = piece_level;
    piece_level = -1;
    const float scale = ldexpf(1.0f, -l);
    if (!(piece_b > piece_a) ||
        !method.cell(s.level[l], piece, scale * o, scale * d, piece_a, piece_b, iso, hit))
      return false;
    hit.level = l;
    return true;
  }
};

// The gradient of a hit that a level-l leaf reported (its t and cell, set_hit), evaluated in
// that level's cell space and returned in level-0 units (per level-0 cell).
template <int D>
WAVEISO_HD inline void finish_lod_hit(const LodSceneView& s, Vec3<float> o, Vec3<float> d,
                                      float iso, RayHit& hit) {
  const float scale = ldexpf(1.0f, -hit.level);
  finish_hit<D>(s.level[hit.level], scale * o, scale * d, iso, hit);
  for (float& g : hit.gradient) g *= scale;
}

} // namespace detail

template <class CellMethod>
WAVEISO_HD inline RayHit trace_first_hit(const LodSceneView& s, Vec3<float> o, Vec3<float> d,
                                         float t_start, float t_end, float iso,
                                         const CellMethod& method, const LeafList* leaves = nullptr) {
  float t_min = t_start, t_max = t_end;
  if (!detail::clip_to_box<CellMethod::kDegree>(s.level[0], o, d, t_min, t_max)) return RayHit{};
  detail::LodRay<CellMethod> ray{s, method, o, d, iso};
  if (!traverse_leaves(s.level[0].tree, leaves, o, d, t_min, t_max, iso,
                       [&](const int (&leaf)[3], int depth, float enter, float exit) {
                         int lo[3], hi[3];
                         const int l = detail::lod_leaf_cells(s, leaf, depth, lo, hi);
                         return ray.leaf(l, lo, hi, enter, exit);
                       }))
    ray.finish();
  if (ray.hit.hit) detail::finish_lod_hit<CellMethod::kDegree>(s, o, d, iso, ray.hit);
  return ray.hit;
}

template <int D>
WAVEISO_HD inline RayHit trace_first_hit(const LodSceneView& s, Vec3<float> o, Vec3<float> d,
                                         float t_start, float t_end, float iso,
                                         const SamplingMethod<D>& method,
                                         const LeafList* leaves = nullptr) {
  RayHit hit;
  float t_min = t_start, t_max = t_end;
  if (!detail::clip_to_box<D>(s.level[0], o, d, t_min, t_max)) return hit;
  detail::SampleMarch<D> march{method, iso};
  detail::for_each_lod_leaf(s, leaves, o, d, t_min, t_max, iso,
                            [&](const SceneView& ls, int l, const int (&)[3], const int (&)[3],
                                Vec3<float> ol, Vec3<float> dl, float ta, float tb) {
    if (!march.leaf(ls, ol, dl, ta, tb, hit)) return false;
    hit.level = l;
    return true;
  });
  if (hit.hit) detail::finish_lod_hit<D>(s, o, d, iso, hit);
  return hit;
}

} // namespace waveiso
