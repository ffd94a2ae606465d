// Front-to-back parametric octree traversal: Revelles, Ureña & Lastra, "An efficient parametric
// algorithm for octree traversal", WSCG 2000 [RUL00].
//
// Each node carries the ray parameters at its three slab pairs (t0, t1) and midplanes (tm); the
// children pierced by the ray follow from comparisons of these alone, in ray order, via the
// paper's first-node rule and successor table. Axes with a negative direction are mirrored so
// that the table only handles positive directions (bit `mask` flips the child index back). No
// recursion: an explicit stack of one frame per level. A zero direction component gets
// t0 = -inf, t1 = +inf and midplane ±inf by the side the origin lies on (no NaN arithmetic).
//
// Every plane's parameter is MirroredRay::t of the plane alone, (p - o) · (1 / d), rather than
// [RUL00]'s midpoint of the parent's two: the same float for a plane whichever node reaches it,
// so a leaf's [enter, exit] can be computed without the walk that found it (accel/leaf_list.h
// does, for leaves listed once per block of rays).
//
// Leaves whose range holds the isovalue come out in front-to-back order, clipped to
// [t_min, t_max].
#pragma once

#include "waveiso/accel/octree.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"

namespace waveiso {

namespace detail {

WAVEISO_HD inline float max3(const float (&v)[3]) { return max_value(v[0], max_value(v[1], v[2])); }
WAVEISO_HD inline float min3(const float (&v)[3]) { return min_value(v[0], min_value(v[1], v[2])); }

// [RUL00] Table 1: the first child entered, from the entry plane.
WAVEISO_HD WAVEISO_INLINE int first_child(const float (&t0)[3], const float (&tm)[3]) {
  int c = 0;
  if (t0[0] >= t0[1] && t0[0] >= t0[2]) { // enters through a YZ plane
    if (tm[1] < t0[0]) c |= 2;
    if (tm[2] < t0[0]) c |= 1;
  } else if (t0[1] >= t0[2]) { // XZ plane
    if (tm[0] < t0[1]) c |= 4;
    if (tm[2] < t0[1]) c |= 1;
  } else { // XY plane
    if (tm[0] < t0[2]) c |= 4;
    if (tm[1] < t0[2]) c |= 2;
  }
  return c;
}

WAVEISO_HD WAVEISO_INLINE int successor(float a, int ia, float b, int ib, float c, int ic) {
  const bool a_first = a < b;
  return (a_first ? a : b) < c ? (a_first ? ia : ib) : ic;
}

// [RUL00] Table 2: the child after `c` (8 = none); child bits: 4 = x, 2 = y, 1 = z. The table
// in closed form: per axis, a child in the lower half leaves it at the midplane, into the child
// with that bit set; one in the upper half leaves the node there (8). Selects instead of the
// table's switch, which compiled to an indirect jump per child; tests/cpp/test_traverse.cpp
// checks the closed form against the table.
WAVEISO_HD WAVEISO_INLINE int next_child(int c, const float (&tm)[3], const float (&t1)[3]) {
  const bool ux = (c & 4) != 0, uy = (c & 2) != 0, uz = (c & 1) != 0;
  return successor(ux ? t1[0] : tm[0], ux ? 8 : c | 4, uy ? t1[1] : tm[1], uy ? 8 : c | 2,
                   uz ? t1[2] : tm[2], uz ? 8 : c | 1);
}

} // namespace detail

// A ray in the mirrored frame of an octree domain of `size` cells: every direction component
// >= 0 (axis a flipped, p -> size - p, where bit 4 >> a of `mask` is set). t(a, p) is the ray
// parameter at plane p of axis a, for the axes that are not parallel.
struct MirroredRay {
  float o[3], d[3], rd[3]; // rd = 1 / d
  int mask = 0;
  bool parallel = false; // some d[a] is ±0 (or so small that 1 / d overflows)

  WAVEISO_HD WAVEISO_INLINE MirroredRay(Vec3<float> origin, Vec3<float> dir, float size) {
    for (int a = 0; a < 3; ++a) {
      o[a] = origin[a];
      d[a] = dir[a];
      if (d[a] < 0.0f) {
        o[a] = size - o[a];
        d[a] = -d[a];
        mask |= 4 >> a;
      }
      rd[a] = 1.0f / d[a];
      // d = ±0 (-0 is not mirrored: its 1 / d is -inf), or 1 / d overflows: parallel to axis a
      if (!(d[a] > 0.0f) || !(rd[a] < __builtin_huge_valf())) {
        d[a] = 0.0f;
        parallel = true;
      }
    }
  }
  WAVEISO_HD WAVEISO_INLINE bool moves(int a) const { return d[a] > 0.0f; }
  WAVEISO_HD WAVEISO_INLINE float t(int a, float p) const { return (p - o[a]) * rd[a]; }
};

// The traversal as a resumable walker: next_leaf() yields the next leaf in ray order whose range
// holds the isovalue, clipped to [t_min, t_max]. Caller-owned state (an explicit stack of one
// node per level), so that a caller can advance it a leaf at a time; traverse_octree() below
// is the callback form. o, d: the ray in cell space (d need not be unit).
class OctreeWalker {
 public:
  WAVEISO_HD OctreeWalker(const OctreeView& tree, Vec3<float> o, Vec3<float> d, float t_min,
                          float t_max, float iso)
      : tree_(&tree), t_min_(t_min), t_max_(t_max), iso_(iso), ray_(o, d, float(tree.domain_cells())) {
    constexpr float kInf = __builtin_huge_valf();
    const float size = float(tree.domain_cells());
    float t0[3], t1[3];
    for (int a = 0; a < 3; ++a) {
      if (ray_.moves(a)) {
        t0[a] = ray_.t(a, 0.0f);
        t1[a] = ray_.t(a, size);
      } else {
        if (ray_.o[a] < 0.0f || ray_.o[a] > size) return; // parallel to a slab it is outside of
        t0[a] = -kInf;
        t1[a] = kInf;
      }
    }
    if (!tree.node(0, 0, 0, 0).contains(iso) || detail::max3(t0) > detail::min3(t1)) return;
    const int root[3] = {0, 0, 0};
    if (tree.is_leaf(0, 0, 0, 0)) { // the root is the only leaf
      root_leaf_ = true;
      root_enter_ = max_value(detail::max3(t0), t_min);
      root_exit_ = min_value(detail::min3(t1), t_max);
      return;
    }
    push(t0, t1, root, 0);
  }

  // The next leaf (its index at its depth, and [enter, exit] of the ray in it), or false when
  // there is none. `depth` is leaf_level() except at the stop nodes of a multiresolution tree.
  WAVEISO_HD WAVEISO_HOST_NOINLINE bool next_leaf(int (&leaf)[3], float& enter, float& exit, int& depth) {
    if (root_leaf_) {
      root_leaf_ = false;
      depth = 0;
      leaf[0] = leaf[1] = leaf[2] = 0;
      enter = root_enter_;
      exit = root_exit_;
      return enter <= exit;
    }
    while (sp_ > 0) {
      Node& f = stack_[sp_ - 1];
      if (f.next >= 8) {
        --sp_;
        continue;
      }
      const int c = f.next;
      f.next = detail::next_child(c, f.tm, f.t1);
      float c0[3], c1[3];
      int cm[3], real[3];
      const int level = f.level + 1;
      const int side = 1 << level;
      for (int a = 0; a < 3; ++a) {
        const bool upper = (c & (4 >> a)) != 0;
        c0[a] = upper ? f.tm[a] : f.t0[a];
        c1[a] = upper ? f.t1[a] : f.tm[a];
        cm[a] = 2 * f.m[a] + (upper ? 1 : 0);
        real[a] = (ray_.mask & (4 >> a)) ? side - 1 - cm[a] : cm[a];
      }
      const float en = max_value(detail::max3(c0), t_min_), ex = min_value(detail::min3(c1), t_max_);
      if (en > ex) continue;
      if (!tree_->holds(level, real[0], real[1], real[2], iso_)) continue;
      if (tree_->is_leaf(level, real[0], real[1], real[2])) {
        for (int a = 0; a < 3; ++a) leaf[a] = real[a];
        depth = level;
        enter = en;
        exit = ex;
        return true;
      }
      push(c0, c1, cm, level);
    }
    return false;
  }

  WAVEISO_HD bool next_leaf(int (&leaf)[3], float& enter, float& exit) {
    int depth;
    return next_leaf(leaf, enter, exit, depth);
  }

 private:
  struct Node {
    float t0[3], tm[3], t1[3];
    int m[3]; // node index in mirrored coordinates
    int level, next;
  };

  WAVEISO_HD WAVEISO_INLINE void push(const float (&a0)[3], const float (&a1)[3], const int (&m)[3],
                                      int level) {
    constexpr float kInf = __builtin_huge_valf();
    Node& f = stack_[sp_++];
    const float half = float(tree_->domain_cells() >> level) * 0.5f; // half the node side
    for (int a = 0; a < 3; ++a) {
      f.t0[a] = a0[a];
      f.t1[a] = a1[a];
      f.m[a] = m[a];
      const float mid = float(2 * m[a] + 1) * half; // exact: an integer below 2^24
      if (ray_.moves(a)) f.tm[a] = ray_.t(a, mid);
      else f.tm[a] = (ray_.o[a] < mid) ? kInf : -kInf; // parallel: one side of the midplane forever
    }
    f.level = level;
    f.next = detail::first_child(f.t0, f.tm);
  }

  const OctreeView* tree_ = nullptr;
  float t_min_ = 0, t_max_ = 0, iso_ = 0;
  MirroredRay ray_;
  Node stack_[kMaxOctreeLevels];
  int sp_ = 0;
  bool root_leaf_ = false;
  float root_enter_ = 0, root_exit_ = 0;
};

// Callback form: visit(leaf_i, leaf_j, leaf_k, t_enter, t_exit) for each leaf the walker yields;
// returns true when visit returned true (stopping the walk).
template <class Visit>
WAVEISO_HD bool traverse_octree(const OctreeView& tree, Vec3<float> o, Vec3<float> d, float t_min,
                                float t_max, float iso, Visit&& visit) {
  OctreeWalker walker(tree, o, d, t_min, t_max, iso);
  int leaf[3];
  float enter, exit;
  while (walker.next_leaf(leaf, enter, exit))
    if (visit(leaf[0], leaf[1], leaf[2], enter, exit)) return true;
  return false;
}

} // namespace waveiso
