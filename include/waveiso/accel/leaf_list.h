// The leaves a block of rays can reach, listed once for the block, and each ray's walk over the
// list in place of its own octree walk (traverse.h).
//
// The block's cone walk (ray_cone.h) meets every leaf that any of the block's rays can enter
// with the isovalue in its range. Listed in the order of walk_cone_leaves for the cone's mirror
// mask, those leaves are front to back for every ray with that mask, so a ray can find its
// leaves by testing each entry's box in turn: no stack, no child ranges, no successor table.
// The box test computes a leaf's [enter, exit] exactly as OctreeWalker does (MirroredRay::t of
// the same planes, clipped to the same [t_min, t_max]), and a leaf with a non-empty interval is
// one the walker yields, so the ray meets the same leaves with the same intervals and its frame
// is bitwise the walker's (tests/cpp/test_leaf_list.cpp). Leaves of zero length, which the
// walker may yield at an edge or corner it passes through, are skipped. They hold no cell of
// the ray. The sampling method samples there for the walker: at a point of the neighbouring
// leaf's box too, so of the sign of the space around it, and the march's brackets stay the
// same unless that sample is exactly zero or its sign rounds the other way. A multiresolution
// trace composes a coarse cell once over consecutive leaves inside it (render/trace_lod.h); a
// zero-length leaf of another cell between two such leaves splits that composition in two for
// the walker only, which can move such a ray's hit by float rounding, or turn a tangential
// contact into a hit or a miss. (These need a ray through a leaf's edge to float precision;
// the frames of tests/cpp/test_ray_cone.cpp are bitwise the walker's.)
//
// A ray whose mask differs (a block across which a direction component changes sign), a ray
// parallel to an axis, and a block whose leaves overflow the list walk the octree as before.
#pragma once

#include "waveiso/accel/octree.h"
#include "waveiso/accel/ray_cone.h"
#include "waveiso/accel/traverse.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"

namespace waveiso {

struct LeafList {
  // Enough for nearly every 16×16 block of the Table 3 frames: the foot's lists run to 512
  // leaves and still cost a ray less than its own walk (BENCHMARKS.md, Table 3, "Leaf lists").
  // 20 KB, on the CPU tile's stack.
  static constexpr int kCapacity = 512;
  struct Entry {
    float lo[3], hi[3]; // the leaf's box in the mirrored frame (cells; exact integers)
    int leaf[3];        // its index at its depth
    int depth;
  };
  int mask = 0;
  int count = 0;
  bool complete = true; // false: more leaves than kCapacity, the list is not used
  Entry entries[kCapacity];

  WAVEISO_HD bool serves(const MirroredRay& ray) const { return complete && !ray.parallel && ray.mask == mask; }
};

// The leaves of the cone of `cam`'s pixels in rows [r0, r1) and columns [c0, c1) into `list`, and
// the block's BlockSpan (the same as block_span's).
WAVEISO_HD inline BlockSpan block_leaves(const OctreeView& tree, const CameraFrame& cam, Vec3<float> eye,
                                         Vec3<double> inv_spacing, float iso, int r0, int r1, int c0,
                                         int c1, LeafList& list) {
  const RayCone cone = make_tile_cone(cam, eye, inv_spacing, r0, r1, c0, c1);
  const double size = double(tree.domain_cells());
  list.mask = cone.mask;
  list.count = 0;
  list.complete = true;
  const ConeSpan span = walk_cone_leaves(
      tree, cone, iso, cone.mask,
      [&](int level, int i, int j, int k, const double (&lo)[3], const double (&hi)[3]) {
        if (list.count == LeafList::kCapacity) {
          list.complete = false;
          return;
        }
        LeafList::Entry& e = list.entries[list.count++];
        const int idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          const bool mirrored = (cone.mask & (4 >> a)) != 0;
          e.lo[a] = float(mirrored ? size - hi[a] : lo[a]);
          e.hi[a] = float(mirrored ? size - lo[a] : hi[a]);
          e.leaf[a] = idx[a];
        }
        e.depth = level;
      });
  return block_span_of(span, inv_spacing);
}

// One ray's walk over a list that serves it: next_leaf() as OctreeWalker's.
class ListedLeafWalker {
 public:
  WAVEISO_HD WAVEISO_INLINE ListedLeafWalker(const LeafList& list, const MirroredRay& ray, float t_min,
                                             float t_max)
      : list_(&list), ray_(&ray), t_min_(t_min), t_max_(t_max) {}

  WAVEISO_HD WAVEISO_INLINE bool next_leaf(int (&leaf)[3], float& enter, float& exit, int& depth) {
    while (next_ < list_->count) {
      const LeafList::Entry& e = list_->entries[next_++];
      float t0[3], t1[3];
      for (int a = 0; a < 3; ++a) {
        t0[a] = ray_->t(a, e.lo[a]);
        t1[a] = ray_->t(a, e.hi[a]);
      }
      const float en = max_value(detail::max3(t0), t_min_), ex = min_value(detail::min3(t1), t_max_);
      if (!(en < ex)) continue;
      for (int a = 0; a < 3; ++a) leaf[a] = e.leaf[a];
      depth = e.depth;
      enter = en;
      exit = ex;
      return true;
    }
    return false;
  }

 private:
  const LeafList* list_;
  const MirroredRay* ray_;
  float t_min_, t_max_;
  int next_ = 0;
};

// visit(leaf, depth, enter, exit) for each leaf of the ray in order, from `list` where it serves
// the ray, else from its own octree walk; returns true when visit did (stopping the walk). The
// two loops are written out: shared as an always-inline helper, they kept the AVX2 twins'
// flattening (src/cpu/cpu_isa.h) from inlining the cell method, and the listed tri-linear Bucky
// frame took as long as the walked one (0.73 of it with the loops here).
template <class Visit>
WAVEISO_HD bool traverse_leaves(const OctreeView& tree, const LeafList* list, Vec3<float> o, Vec3<float> d,
                                float t_min, float t_max, float iso, Visit&& visit) {
  int leaf[3], depth;
  float enter, exit;
  if (list != nullptr) {
    const MirroredRay ray(o, d, float(tree.domain_cells()));
    if (list->serves(ray)) {
      ListedLeafWalker walker(*list, ray, t_min, t_max);
      while (walker.next_leaf(leaf, enter, exit, depth))
        if (visit(leaf, depth, enter, exit)) return true;
      return false;
    }
  }
  OctreeWalker walker(tree, o, d, t_min, t_max, iso);
  while (walker.next_leaf(leaf, enter, exit, depth))
    if (visit(leaf, depth, enter, exit)) return true;
  return false;
}

} // namespace waveiso
