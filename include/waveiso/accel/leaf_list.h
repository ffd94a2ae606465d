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

// Compiled for the host by GCC or Clang, a ray tests eight entries at once (ListedLeafWalker):
// the same float operations per entry as one at a time, in the same order, so the same
// intervals. Up to 8 % faster frames where lists were long (the foot's, of about 150 entries at
// leaves of 4³ cells; about 500 now), no measurable change on the shorter lists of the other
// Table 3 frames (BENCHMARKS.md, "Leaf lists in lanes"). nvcc compiles the one-at-a-time test.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define WAVEISO_LEAF_LIST_LANES 1
typedef float LeafLanes __attribute__((vector_size(32)));
typedef int LeafLaneMask __attribute__((vector_size(32)));
#endif

struct LeafList {
  // Enough for nearly every 16×16 block of the Table 3 frames at the default leaf size (b = 2):
  // the foot's lists run to 1857 (tri-cubic) and 2274 leaves (tri-linear, 2 of its 322 blocks
  // with leaves overflow), and its frames with lists take 0.62–0.84 of the time with the rays'
  // own walks. At 512 entries, 40 % of its blocks overflowed and b = 2 lost to b = 4 there
  // (BENCHMARKS.md, Table 3, "Leaves of 2³ cells"). 80 KB, on the CPU tile's stack.
  static constexpr int kCapacity = 2048;
  static constexpr int kLanes = 8; // entries a ray tests at once
  static_assert(kCapacity % kLanes == 0, "whole sets of lanes");
  int mask = 0;
  int count = 0;
  bool complete = true; // false: more leaves than kCapacity, the list is not used
  // Entry e, by axis (for the lanes): the leaf's box in the mirrored frame (cells; exact
  // integers), its index at its depth, and its depth. Entries count..(count rounded up to
  // kLanes) - 1 are filled with empty boxes, so that the lanes read set values; the walker
  // masks them off.
  alignas(32) float lo[3][kCapacity], hi[3][kCapacity];
  int leaf[3][kCapacity];
  int depth[kCapacity];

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
        const int e = list.count++;
        const int idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          const bool mirrored = (cone.mask & (4 >> a)) != 0;
          list.lo[a][e] = float(mirrored ? size - hi[a] : lo[a]);
          list.hi[a][e] = float(mirrored ? size - lo[a] : hi[a]);
          list.leaf[a][e] = idx[a];
        }
        list.depth[e] = level;
      });
  for (int e = list.count; e % LeafList::kLanes != 0; ++e) { // the last lanes' unused entries
    for (int a = 0; a < 3; ++a) {
      list.lo[a][e] = __builtin_huge_valf();
      list.hi[a][e] = -__builtin_huge_valf();
      list.leaf[a][e] = 0;
    }
    list.depth[e] = 0;
  }
  return block_span_of(span, inv_spacing);
}

// One ray's walk over a list that serves it: next_leaf() as OctreeWalker's. From entry `first`
// on: a ray that a packet walked that far (src/cpu/ray_packet.h) goes on alone.
class ListedLeafWalker {
 public:
  WAVEISO_HD WAVEISO_INLINE ListedLeafWalker(const LeafList& list, const MirroredRay& ray, float t_min,
                                             float t_max, int first = 0)
      : list_(&list), ray_(&ray), t_min_(t_min), t_max_(t_max), first_(first) {
#ifdef WAVEISO_LEAF_LIST_LANES
    next_ = first & ~(LeafList::kLanes - 1); // whole sets of lanes, inside the padded entries
#else
    next_ = first;
#endif
  }

  WAVEISO_HD WAVEISO_INLINE bool next_leaf(int (&leaf)[3], float& enter, float& exit, int& depth) {
#ifdef WAVEISO_LEAF_LIST_LANES
    // the entered entries of the lanes tested last, in list order, then the next lanes'
    while (entered_ == 0) {
      if (next_ >= list_->count) return false;
      test_lanes(next_);
      const int used = list_->count - next_; // the last lanes may hold fewer entries
      if (used < LeafList::kLanes) entered_ &= (1u << used) - 1u;
      if (next_ < first_) entered_ &= ~0u << (first_ - next_); // the first set's entries before `first`
      base_ = next_;
      next_ += LeafList::kLanes;
    }
    const int l = __builtin_ctz(entered_);
    entered_ &= entered_ - 1u;
    yield(base_ + l, enter_[l], exit_[l], leaf, enter, exit, depth);
    return true;
#else
    return next_leaf_one_at_a_time(leaf, enter, exit, depth);
#endif
  }

  // The entries one at a time: nvcc's next_leaf, and on the host the lanes' reference
  // (tests/cpp/test_leaf_list.cpp). A walker takes one of the two, not both.
  WAVEISO_HD WAVEISO_INLINE bool next_leaf_one_at_a_time(int (&leaf)[3], float& enter, float& exit, int& depth) {
    while (next_ < list_->count) {
      const int e = next_++;
      if (e < first_) continue;
      float t0[3], t1[3];
      for (int a = 0; a < 3; ++a) {
        t0[a] = ray_->t(a, list_->lo[a][e]);
        t1[a] = ray_->t(a, list_->hi[a][e]);
      }
      const float en = max_value(detail::max3(t0), t_min_), ex = min_value(detail::min3(t1), t_max_);
      if (!(en < ex)) continue;
      yield(e, en, ex, leaf, enter, exit, depth);
      return true;
    }
    return false;
  }

 private:
  WAVEISO_HD WAVEISO_INLINE void yield(int e, float en, float ex, int (&leaf)[3], float& enter, float& exit,
                                       int& depth) const {
    for (int a = 0; a < 3; ++a) leaf[a] = list_->leaf[a][e];
    depth = list_->depth[e];
    enter = en;
    exit = ex;
  }

#ifdef WAVEISO_LEAF_LIST_LANES
  // The intervals of entries first..first + kLanes - 1, with next_leaf_one_at_a_time's
  // operations in its order (MirroredRay::t, then max3, min3 and the clip as selects: max_value
  // is a > b ? a : b, min_value a < b ? a : b, as the vectors' ?: here), and the bits of those
  // entered.
  WAVEISO_INLINE void test_lanes(int first) {
    static_assert(sizeof(LeafLanes) == LeafList::kLanes * sizeof(float), "one entry per lane");
    LeafLanes t0[3], t1[3];
    for (int a = 0; a < 3; ++a) {
      LeafLanes lo, hi;
      __builtin_memcpy(&lo, &list_->lo[a][first], sizeof lo);
      __builtin_memcpy(&hi, &list_->hi[a][first], sizeof hi);
      const float o = ray_->o[a], rd = ray_->rd[a];
      t0[a] = (lo - o) * rd;
      t1[a] = (hi - o) * rd;
    }
    const LeafLanes t0_yz = t0[1] > t0[2] ? t0[1] : t0[2], t1_yz = t1[1] < t1[2] ? t1[1] : t1[2];
    const LeafLanes t0_max = t0[0] > t0_yz ? t0[0] : t0_yz, t1_min = t1[0] < t1_yz ? t1[0] : t1_yz;
    // broadcast as is (0 + t_min would turn a -0 into +0)
    const float lo_t = t_min_, hi_t = t_max_;
    const LeafLanes t_min = {lo_t, lo_t, lo_t, lo_t, lo_t, lo_t, lo_t, lo_t};
    const LeafLanes t_max = {hi_t, hi_t, hi_t, hi_t, hi_t, hi_t, hi_t, hi_t};
    const LeafLanes en = t0_max > t_min ? t0_max : t_min, ex = t1_min < t_max ? t1_min : t_max;
    const LeafLaneMask in = en < ex;
    int in_lanes[LeafList::kLanes]; // from an array: GCC 12's UBSan misreads a vector's lane index
    __builtin_memcpy(in_lanes, &in, sizeof in);
    __builtin_memcpy(enter_, &en, sizeof en);
    __builtin_memcpy(exit_, &ex, sizeof ex);
    entered_ = 0;
    for (int l = 0; l < LeafList::kLanes; ++l) entered_ |= (in_lanes[l] != 0 ? 1u : 0u) << l;
  }
#endif

  const LeafList* list_;
  const MirroredRay* ray_;
  float t_min_, t_max_;
  int first_;
  int next_; // the next entry (with lanes: the first of the next lanes) to test
  // the lanes' state; declared for nvcc too, so that the class has one layout everywhere
  int base_ = 0;         // the first entry of the lanes tested last
  unsigned entered_ = 0; // their entered entries not yet yielded, bit l for entry base_ + l
  float enter_[LeafList::kLanes], exit_[LeafList::kLanes];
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
