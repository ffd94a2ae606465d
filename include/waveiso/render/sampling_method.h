// The sampling baseline [SH05]/[HSS*05] (paper §4.2): evaluate the same B-spline at a fixed step
// along the ray and refine the first sign change by bisection. It can miss features thinner than
// the step. It marches leaf by leaf, not cell by cell, so it has a trace_first_hit of its own.
#pragma once

#include "waveiso/accel/leaf_list.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/render/ray_hit.h"
#include "waveiso/render/scene_view.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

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
