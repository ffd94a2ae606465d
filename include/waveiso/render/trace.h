// The first hit of one ray (DESIGN §1, §4, §5): clip to the box, walk the octree front to back,
// step cell by cell inside each leaf, and find the first root per cell.
//
// Two methods share the traversal:
//   ExactMethod<D, C, F>  compose the cell polynomial along the segment (C) and find its first
//                         root (F): the paper's method, exact up to the root finder's accuracy.
//   SamplingMethod<D>     the baseline [SH05]/[HSS*05]: evaluate the same B-spline at a fixed
//                         step along the ray and refine the first sign change by bisection
//                         (paper §4.2). It can miss features thinner than the step.
// Everything runs in cell space (scene/grid.h), in float, and is the same code on CPU and GPU.
#pragma once

#include "waveiso/accel/leaf_list.h"
#include "waveiso/accel/octree.h"
#include "waveiso/accel/traverse.h"
#include "waveiso/math/vec3.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

// What a renderer needs of a scene, as one pointer-free struct.
struct SceneView {
  CoefficientGrid grid;
  OctreeView tree; // built for the same degree as the trace
  int cells[3];    // cell_count<D>(n) per axis
};

struct RayHit {
  bool hit = false;
  float t = 0.0f;               // ray parameter of the hit
  float gradient[3] = {0, 0, 0}; // analytic gradient of the field there, index-space units
  int cell[3] = {0, 0, 0};       // the cell (cell space) that holds the hit
  int level = 0;                 // wavelet level whose cells were hit (0: full resolution)
};

namespace detail {

// A cell method reports a hit's t and cell; its gradient is evaluated once per ray, after the
// traversal, from the cell's coefficients gathered anew. Keeping the (D+1)^3 coefficients live
// through composition and root finding instead would hold that many more registers in the
// CUDA kernel's hottest loop.
//
// The gradient of f at local coordinates u of cell c: evaluate_with_gradient of the gathered cell.
// Compiled for the host by GCC or Clang, degrees 2 and 3 take a vector form: the same operations
// in the same order, for the D + 1 values of i at once in the lanes of a 4-wide vector, whose
// rows the grid holds contiguously (x is its fastest axis). Bitwise the scalar form
// (tests/cpp/test_hit_gradient.cpp); Bucky frames took 3 % (tri-cubic) and 2 % (tri-quadratic)
// less time, single-threaded. nvcc compiles the scalar form, one thread per ray.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define WAVEISO_HIT_GRADIENT_LANES 1
typedef float HitLanes __attribute__((vector_size(16)));
#endif

template <int D>
WAVEISO_HD inline void hit_gradient(const CoefficientGrid& g, const int (&c)[3], float iso,
                                    const float (&u)[3], float (&gradient)[3]) {
#ifdef WAVEISO_HIT_GRADIENT_LANES
  if constexpr (D >= 2) {
    float wu[D + 1], du[D + 1], wv[D + 1], dv[D + 1], ww[D + 1], dw[D + 1];
    bspline_weights_and_derivatives<D>(u[0], wu, du);
    bspline_weights_and_derivatives<D>(u[1], wv, dv);
    bspline_weights_and_derivatives<D>(u[2], ww, dw);
    const float* base = g.at(c[0] - D / 2, c[1] - D / 2, c[2] - D / 2);
    const HitLanes zero = {0, 0, 0, 0};
    HitLanes s = zero, s_v = zero, s_w = zero; // per i: along j, value, d/dv, d/dw
    for (int j = 0; j <= D; ++j) {
      HitLanes z = zero, z_w = zero; // per i: along k, value, d/dw
      for (int k = 0; k <= D; ++k) {
        const float* row = base + k * g.stride_z + j * g.stride_y;
        HitLanes cell_ijk;
        if constexpr (D == 3) __builtin_memcpy(&cell_ijk, row, sizeof cell_ijk);
        else cell_ijk = HitLanes{row[0], row[1], row[2], 0.0f};
        cell_ijk = cell_ijk - iso; // gather_cell's shift
        z = z + cell_ijk * ww[k];
        z_w = z_w + cell_ijk * dw[k];
      }
      s = s + z * wv[j];
      s_v = s_v + z * dv[j];
      s_w = s_w + z_w * wv[j];
    }
    float r[3] = {0.0f, 0.0f, 0.0f};
    for (int i = 0; i <= D; ++i) {
      r[0] = r[0] + s[i] * du[i];
      r[1] = r[1] + s_v[i] * wu[i];
      r[2] = r[2] + s_w[i] * wu[i];
    }
    for (int a = 0; a < 3; ++a) gradient[a] = r[a];
    return;
  }
#endif
  const BSplineCell<D, float> cell = gather_cell<D, float>(g, c[0], c[1], c[2], iso);
  const auto vg = evaluate_with_gradient(cell, u[0], u[1], u[2]);
  for (int a = 0; a < 3; ++a) gradient[a] = vg.gradient[a];
}

template <int D>
WAVEISO_HD inline void finish_hit(const SceneView& s, Vec3<float> o, Vec3<float> d, float iso,
                                  RayHit& h) {
  const Vec3<float> y = o + h.t * d;
  float u[3];
  for (int a = 0; a < 3; ++a) u[a] = min_value(max_value(y[a] - float(h.cell[a]), 0.0f), 1.0f);
  hit_gradient<D>(s.grid, h.cell, iso, u, h.gradient);
}

WAVEISO_HD inline void set_hit(RayHit& h, float t, const int (&c)[3]) {
  h.hit = true;
  h.t = t;
  for (int a = 0; a < 3; ++a) h.cell[a] = c[a];
}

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

// The ray's piece [ta, tb] in cell c as local cell coordinates (clamped against rounding).
WAVEISO_HD WAVEISO_INLINE CellSegment<float> cell_segment(Vec3<float> o, Vec3<float> d, float ta, float tb,
                                                  const int (&c)[3]) {
  CellSegment<float> seg;
  const Vec3<float> pa = o + ta * d, pb = o + tb * d;
  for (int a = 0; a < 3; ++a) {
    seg.u0[a] = min_value(max_value(pa[a] - float(c[a]), 0.0f), 1.0f);
    seg.u1[a] = min_value(max_value(pb[a] - float(c[a]), 0.0f), 1.0f);
  }
  return seg;
}

// Clip the ray to the volume's box in cell space: [shift, n - 1 + shift] per axis.
template <int D>
WAVEISO_HD WAVEISO_INLINE bool clip_to_box(const SceneView& s, Vec3<float> o, Vec3<float> d, float& t_min,
                                   float& t_max) {
  const float shift = float(kCellShift<D>);
  for (int a = 0; a < 3; ++a) {
    const float lo = shift, hi = float(s.grid.n[a] - 1) + shift;
    if (d[a] == 0.0f) {
      if (o[a] < lo || o[a] > hi) return false;
      continue;
    }
    float ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) {
      const float x = ta;
      ta = tb;
      tb = x;
    }
    t_min = max_value(t_min, ta);
    t_max = min_value(t_max, tb);
  }
  return t_min <= t_max;
}

} // namespace detail

// A cell method: cell(scene, c, o, d, ta, tb, iso, out) looks for the first hit of the ray
// within cell c for t in [ta, tb] and, finding one, sets out's hit, t and cell (detail::set_hit);
// kDegree is the B-spline degree it renders.
template <int D, Composition C, RootFinder F>
struct ExactMethod {
  static constexpr int kDegree = D;
  static constexpr Composition kComposition = C;
  static constexpr RootFinder kRootFinder = F;
  RootOptions<float> roots;

  WAVEISO_HD bool cell(const SceneView& s, const int (&c)[3], Vec3<float> o, Vec3<float> d,
                       float ta, float tb, float iso, RayHit& out) const {
    const BSplineCell<D, float> cell = gather_cell<D, float>(s.grid, c[0], c[1], c[2], iso); // f - iso
    if (!may_contain(cell, 0.0f)) return false; // cheapest test first
    const CellSegment<float> seg = detail::cell_segment(o, d, ta, tb, c);
    Bernstein<3 * D, float> g;
    if (!compose_bernstein_if_may_contain<C>(cell, seg, 0.0f, g)) return false;
    const RootResult<float> r = find_first_root<F>(g, roots);
    if (!r.hit()) return false;
    detail::set_hit(out, ta + r.s * (tb - ta), c);
    return true;
  }
};

template <int D>
struct SamplingMethod {
  float step_t = 0.5f; // ray-parameter distance between samples
  int bisections = 10;
};

namespace detail {

// The cell holding cell-space point y, clamped into the box's cells.
WAVEISO_HD inline void cell_at(const SceneView& s, Vec3<float> y, int (&c)[3]) {
  for (int a = 0; a < 3; ++a) {
    const int ci = int(floorf(y[a]));
    c[a] = ci < 0 ? 0 : (ci > s.cells[a] - 1 ? s.cells[a] - 1 : ci);
  }
}

// f - iso at cell-space point y (clamped into the box's cells), from coefficients shifted by iso
// (see gather_cell).
template <int D>
WAVEISO_HD inline float field_minus_iso(const SceneView& s, Vec3<float> y, float iso) {
  int c[3];
  cell_at(s, y, c);
  float u[3];
  for (int a = 0; a < 3; ++a) u[a] = min_value(max_value(y[a] - float(c[a]), 0.0f), 1.0f);
  return evaluate(gather_cell<D, float>(s.grid, c[0], c[1], c[2], iso), u[0], u[1], u[2]);
}

} // namespace detail

// First hit of the ray o + t·d (cell space) for t in [t_start, t_end], with a cell method. The
// ray's leaves come from `leaves` where that list serves it (accel/leaf_list.h), else from its
// own octree walk; the hit is the same either way.
template <class CellMethod>
WAVEISO_HD inline RayHit trace_first_hit(const SceneView& s, Vec3<float> o, Vec3<float> d,
                                         float t_start, float t_end, float iso,
                                         const CellMethod& method, const LeafList* leaves = nullptr) {
  RayHit hit;
  float t_min = t_start, t_max = t_end;
  if (!detail::clip_to_box<CellMethod::kDegree>(s, o, d, t_min, t_max)) return hit;
  const MirroredRay ray(o, d, float(s.tree.domain_cells()));
  traverse_leaves(s.tree, leaves, o, d, t_min, t_max, iso, [&](const int (&leaf)[3], int, float ta, float tb) {
    return detail::for_each_cell(s, ray, leaf, ta, tb, [&](const int (&c)[3], float a, float b) {
      return method.cell(s, c, o, d, a, b, iso, hit);
    });
  });
  if (hit.hit) detail::finish_hit<CellMethod::kDegree>(s, o, d, iso, hit);
  return hit;
}

namespace detail {

// The sampling method's march along one ray, leaf by leaf. Samples lie on the grid k·step from
// the eye (so where a ray's search starts does not move them) plus each leaf's exit point, and
// the first leaf's entry point. The last sample is kept across skipped leaves: the field is
// continuous and keeps one side of iso in a skipped region, so the sign carries over and no
// crossing is lost at a leaf boundary; for the same reason a crossing found in a leaf lies
// between the leaf's entry and the sample, and bisection stays inside the leaf (whose scene `s`
// is the only one a multiresolution trace may read there).
template <int D>
struct SampleMarch {
  const SamplingMethod<D>& method;
  float iso;
  bool has_prev = false;
  float prev_t = 0.0f, prev_f = 0.0f;

  // The leaf's ray piece [ta, tb]; o, d in the cell space of `s`. True when `hit` was set
  // (its t and cell: set_hit).
  WAVEISO_HD bool leaf(const SceneView& s, Vec3<float> o, Vec3<float> d, float ta, float tb,
                       RayHit& hit) {
    const float h = method.step_t;
    if (!has_prev) {
      // The first leaf may already hold the crossing (the octree's bounds are tight): sample its
      // entry point too, or a crossing before the first grid sample would go unseen.
      const float f = field_minus_iso<D>(s, o + ta * d, iso);
      if (f == 0.0f) return found(s, o, d, ta, hit);
      has_prev = true;
      prev_t = ta;
      prev_f = f;
    }
    // an integer sample counter: a float one stops growing at 2^24 and would never end the loop
    for (long long k = (long long)ceilf(ta / h);; ++k) {
      float t = float(k) * h;
      const bool last = !(t < tb);
      if (last) t = tb;
      const float f = field_minus_iso<D>(s, o + t * d, iso);
      if (f == 0.0f || (f > 0.0f) != (prev_f > 0.0f)) {
        float a = max_value(prev_t, ta), b = t, fa = prev_f;
        for (int i = 0; f != 0.0f && i < method.bisections; ++i) {
          const float m = 0.5f * (a + b);
          const float fm = field_minus_iso<D>(s, o + m * d, iso);
          if ((fm > 0.0f) == (fa > 0.0f)) {
            a = m;
            fa = fm;
          } else {
            b = m;
          }
        }
        return found(s, o, d, (f == 0.0f) ? t : 0.5f * (a + b), hit);
      }
      prev_t = t;
      prev_f = f;
      if (last) return false;
    }
  }

  WAVEISO_HD static bool found(const SceneView& s, Vec3<float> o, Vec3<float> d, float t, RayHit& hit) {
    int c[3];
    cell_at(s, o + t * d, c);
    set_hit(hit, t, c);
    return true;
  }
};

} // namespace detail

template <int D>
WAVEISO_HD inline RayHit trace_first_hit(const SceneView& s, Vec3<float> o, Vec3<float> d,
                                         float t_start, float t_end, float iso,
                                         const SamplingMethod<D>& method,
                                         const LeafList* leaves = nullptr) {
  RayHit hit;
  float t_min = t_start, t_max = t_end;
  if (!detail::clip_to_box<D>(s, o, d, t_min, t_max)) return hit;
  detail::SampleMarch<D> march{method, iso};
  traverse_leaves(s.tree, leaves, o, d, t_min, t_max, iso, [&](const int (&)[3], int, float ta, float tb) {
    return march.leaf(s, o, d, ta, tb, hit);
  });
  if (hit.hit) detail::finish_hit<D>(s, o, d, iso, hit);
  return hit;
}

} // namespace waveiso
