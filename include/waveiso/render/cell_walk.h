// The cells of one octree leaf in ray order (a 3-D DDA), each with the ray's [ta, tb] in it.
#pragma once

#include "waveiso/accel/traverse.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/render/scene_view.h"

namespace waveiso {
namespace detail {

// Steps through the cells of one leaf between t_enter and t_exit (3-D DDA in ray order):
// next_cell() yields each cell and the ray's [ta, tb] in it. Resumable, like OctreeWalker.
//
// It walks in the mirrored frame of a MirroredRay (accel/traverse.h), where every cell index
// only grows, and takes each plane's ray parameter as MirroredRay::t of that plane, as the
// octree walk and the leaf lists do for theirs. So [ta, tb] is the slab test of the cell's box
// clipped to [t_enter, t_exit], (max of its entry planes, min of its exit planes): at each step
// the plane crossed is the new cell's last entry plane. The first cell is picked by the same
// planes (not by the floor of the entry point, which rounding can put in a neighbour). A ray
// packet, which slab-tests the cells of a leaf in the mirrored frame's lexicographic order
// (src/cpu/ray_packet.h), therefore meets the same cells with the same intervals, bit for bit
// (tests/cpp/test_ray_packet.cpp).
class LeafCellWalker {
 public:
  // A leaf of the single-resolution octree; `ray` in the mirrored frame of the octree's domain
  // (that of the leaf lists and the octree walk), made once per ray.
  WAVEISO_HD WAVEISO_INLINE LeafCellWalker(const SceneView& s, const MirroredRay& ray, const int (&leaf)[3],
                                           float t_enter, float t_exit)
      : ray_(ray), size_(s.tree.domain_cells()), t_(t_enter), t_exit_(t_exit) {
    const int b = s.tree.leaf_cells;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = leaf[a] * b;
      hi[a] = min_value(lo[a] + b - 1, s.cells[a] - 1);
    }
    start(lo, hi);
  }

  // The cells [lo, hi] per axis (a multiresolution leaf of any size: trace_lod.h), in the
  // mirrored frame of a domain of `size` cells per side: for a level-l leaf, the octree's domain
  // scaled by 2^-l, so a level-0 leaf is walked exactly as by the constructor above, and a leaf
  // of any level as by packets (src/cpu/ray_packet.h, LevelRays).
  WAVEISO_HD WAVEISO_INLINE LeafCellWalker(const int (&lo)[3], const int (&hi)[3], int size, Vec3<float> o,
                                           Vec3<float> d, float t_enter, float t_exit)
      : ray_(o, d, float(size)), size_(size), t_(t_enter), t_exit_(t_exit) {
    start(lo, hi);
  }

  WAVEISO_HD WAVEISO_INLINE bool next_cell(int (&c)[3], float& ta, float& tb) {
    while (!done_) {
      // the axis whose next plane comes first (ties: the lower axis), by selects rather than an
      // index into the arrays, so that the walker's state can stay in registers
      const bool y_first = next_[1] < next_[0];
      const float t_xy = y_first ? next_[1] : next_[0];
      const bool z_first = next_[2] < t_xy;
      const float t_cell_exit = z_first ? next_[2] : t_xy;
      const float t_end = min_value(t_cell_exit, t_exit_);
      const float t_start = t_;
      for (int a = 0; a < 3; ++a) c[a] = (ray_.mask & (4 >> a)) != 0 ? size_ - 1 - m_[a] : m_[a];
      // advance to the next cell for the following call
      if (!(t_cell_exit < t_exit_)) {
        done_ = true;
      } else {
        for (int a = 0; a < 3; ++a) {
          const bool stepped = a == 2 ? z_first : (!z_first && (a == 1) == y_first);
          if (!stepped) continue;
          ++m_[a];
          next_[a] = exit_of(a);
          if (m_[a] > hi_[a]) done_ = true;
        }
        if (t_cell_exit > t_) t_ = t_cell_exit;
      }
      if (t_end > t_start) {
        ta = t_start;
        tb = t_end;
        return true;
      }
    }
    return false;
  }

 private:
  // lo, hi: cell indices; kept in the mirrored frame, where lo_[a] <= m_[a] <= hi_[a].
  WAVEISO_HD WAVEISO_INLINE void start(const int (&lo)[3], const int (&hi)[3]) {
    float t0[3]; // the first cell's entry planes
    for (int a = 0; a < 3; ++a) {
      const bool mirrored = (ray_.mask & (4 >> a)) != 0;
      lo_[a] = mirrored ? size_ - 1 - hi[a] : lo[a];
      hi_[a] = mirrored ? size_ - 1 - lo[a] : hi[a];
      // the cell of the entry point (clamped into the leaf: rounding can put the point a hair
      // outside), then moved to the one whose planes bracket t_enter: t(m) <= t_enter < t(m + 1)
      const int ci = int(floorf(ray_.o[a] + t_ * ray_.d[a]));
      int m = ci < lo_[a] ? lo_[a] : (ci > hi_[a] ? hi_[a] : ci);
      if (ray_.moves(a)) {
        while (m > lo_[a] && ray_.t(a, float(m)) > t_) --m;
        while (m < hi_[a] && !(ray_.t(a, float(m + 1)) > t_)) ++m;
      }
      m_[a] = m;
      next_[a] = exit_of(a);
      t0[a] = ray_.moves(a) ? ray_.t(a, float(m)) : -__builtin_huge_valf();
    }
    // The first cell starts at its last entry plane where that comes after t_enter: where the
    // leaf's entry came from another plane of the same place (the box clip's) and rounded lower.
    t_ = max_value(max_value(t0[0], max_value(t0[1], t0[2])), t_);
  }

  // The ray parameter where it leaves the current cell across axis a's next plane (+inf when
  // it runs parallel to them). Kept per axis and redone only for the axis stepped.
  WAVEISO_HD WAVEISO_INLINE float exit_of(int a) const {
    return ray_.moves(a) ? ray_.t(a, float(m_[a] + 1)) : __builtin_huge_valf();
  }

  MirroredRay ray_;
  int size_; // the mirror: index c is size_ - 1 - c on a mirrored axis
  int lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0}, m_[3] = {0, 0, 0};
  float next_[3] = {0, 0, 0}; // exit_of(a) for the current cell
  float t_ = 0, t_exit_ = 0;
  bool done_ = false;
};

// Callback form: cell_fn(c, ta, tb) for each cell of the leaf; stops when it returns true.
template <class CellFn>
WAVEISO_HD inline bool for_each_cell(const SceneView& s, const MirroredRay& ray, const int (&leaf)[3],
                                     float t_enter, float t_exit, CellFn&& cell_fn) {
  LeafCellWalker walker(s, ray, leaf, t_enter, t_exit);
  int c[3];
  float ta, tb;
  while (walker.next_cell(c, ta, tb))
    if (cell_fn(c, ta, tb)) return true;
  return false;
}

} // namespace detail

} // namespace waveiso
