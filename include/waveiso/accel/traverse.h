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
// visit(leaf_i, leaf_j, leaf_k, t_enter, t_exit) is called for every leaf whose range holds the
// isovalue, clipped to [t_min, t_max], in front-to-back order; returning true stops the walk.
#pragma once

#include "waveiso/accel/octree.h"
#include "waveiso/math/vec3.h"

namespace waveiso {

namespace detail {

WAVEISO_HD inline float max3(const float (&v)[3]) { return fmaxf(v[0], fmaxf(v[1], v[2])); }
WAVEISO_HD inline float min3(const float (&v)[3]) { return fminf(v[0], fminf(v[1], v[2])); }

// [RUL00] Table 1: the first child entered, from the entry plane.
WAVEISO_HD inline int first_child(const float (&t0)[3], const float (&tm)[3]) {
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

WAVEISO_HD inline int successor(float a, int ia, float b, int ib, float c, int ic) {
  if (a < b) {
    if (a < c) return ia;
  } else if (b < c) {
    return ib;
  }
  return ic;
}

// [RUL00] Table 2: the child after `c` (8 = none); child bits: 4 = x, 2 = y, 1 = z.
WAVEISO_HD inline int next_child(int c, const float (&tm)[3], const float (&t1)[3]) {
  switch (c) {
    case 0: return successor(tm[0], 4, tm[1], 2, tm[2], 1);
    case 1: return successor(tm[0], 5, tm[1], 3, t1[2], 8);
    case 2: return successor(tm[0], 6, t1[1], 8, tm[2], 3);
    case 3: return successor(tm[0], 7, t1[1], 8, t1[2], 8);
    case 4: return successor(t1[0], 8, tm[1], 6, tm[2], 5);
    case 5: return successor(t1[0], 8, tm[1], 7, t1[2], 8);
    case 6: return successor(t1[0], 8, t1[1], 8, tm[2], 7);
    default: return 8;
  }
}

} // namespace detail

// o, d: the ray in cell space (d need not be unit). Returns true when visit stopped the walk.
template <class Visit>
WAVEISO_HD bool traverse_octree(const OctreeView& tree, Vec3<float> o, Vec3<float> d, float t_min,
                                float t_max, float iso, Visit&& visit) {
  constexpr float kInf = __builtin_huge_valf();
  const float size = float(tree.domain_cells());
  int mask = 0;
  float om[3], dm[3]; // mirrored ray: every direction component >= 0
  float t0[3], t1[3];
  for (int a = 0; a < 3; ++a) {
    om[a] = o[a];
    dm[a] = d[a];
    if (dm[a] < 0.0f) {
      om[a] = size - om[a];
      dm[a] = -dm[a];
      mask |= 4 >> a;
    }
    if (dm[a] > 0.0f) {
      t0[a] = -om[a] / dm[a];
      t1[a] = (size - om[a]) / dm[a];
    } else {
      if (om[a] < 0.0f || om[a] > size) return false;
      t0[a] = -kInf;
      t1[a] = kInf;
    }
  }
  if (!tree.node(0, 0, 0, 0).contains(iso)) return false;
  if (detail::max3(t0) > detail::min3(t1)) return false;

  struct Node {
    float t0[3], tm[3], t1[3];
    int m[3]; // node index in mirrored coordinates
    int level, next;
  } stack[kMaxOctreeLevels];
  int sp = 0;

  auto push = [&](const float (&a0)[3], const float (&a1)[3], const int (&m)[3], int level) {
    Node& f = stack[sp++];
    const float half = float(tree.domain_cells() >> level) * 0.5f; // half the node side
    for (int a = 0; a < 3; ++a) {
      f.t0[a] = a0[a];
      f.t1[a] = a1[a];
      f.m[a] = m[a];
      if (dm[a] > 0.0f) {
        f.tm[a] = 0.5f * (a0[a] + a1[a]);
      } else { // parallel to this axis: the ray stays on one side of the midplane forever
        const float mid = float(m[a]) * 2.0f * half + half;
        f.tm[a] = (om[a] < mid) ? kInf : -kInf;
      }
    }
    f.level = level;
    f.next = detail::first_child(f.t0, f.tm);
  };

  const int root[3] = {0, 0, 0};
  if (tree.levels == 1) { // the root is the only leaf
    const float enter = fmaxf(detail::max3(t0), t_min), exit = fminf(detail::min3(t1), t_max);
    return enter <= exit && visit(0, 0, 0, enter, exit);
  }
  push(t0, t1, root, 0);
  while (sp > 0) {
    Node& f = stack[sp - 1];
    if (f.next >= 8) {
      --sp;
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
      real[a] = (mask & (4 >> a)) ? side - 1 - cm[a] : cm[a];
    }
    const float enter = fmaxf(detail::max3(c0), t_min), exit = fminf(detail::min3(c1), t_max);
    if (enter > exit) continue;
    if (!tree.node(level, real[0], real[1], real[2]).contains(iso)) continue;
    if (level == tree.leaf_level()) {
      if (visit(real[0], real[1], real[2], enter, exit)) return true;
    } else {
      push(c0, c1, cm, level);
    }
  }
  return false;
}

} // namespace waveiso
