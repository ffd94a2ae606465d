// The paper's cell method: where the cell's Bernstein range holds the isovalue, compose its
// B-spline along the ray's piece in it into a univariate polynomial of degree 3D in Bernstein
// form (composition C) and take its first root (root finder F), exact up to the root finder's
// accuracy.
#pragma once

#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/poly/compose.h"
#include "waveiso/render/ray_hit.h"
#include "waveiso/render/scene_view.h"
#include "waveiso/roots/first_root.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

namespace detail {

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

// ExactMethod::cell's per-cell steps alone, in the two-step form of poly/compose.h (bit for bit
// the same arithmetic): gather f - iso, the B-spline range (cheapest test first), the transform
// and the Bernstein range. True when cell c may hold the isovalue, its transform then in t. The
// CPU's packets and cell cache reuse one transform across rays; ExactMethod keeps the fused form
// for the GPU (see compose_bernstein_if_may_contain).
template <int D, Composition C>
WAVEISO_HD inline bool transform_cell(const SceneView& s, const int (&c)[3], float iso,
                                      TransformedCell<C, D, float>& t) {
  const BSplineCell<D, float> cell = gather_cell<D, float>(s.grid, c[0], c[1], c[2], iso);
  return may_contain(cell, 0.0f) && transform_if_may_contain<C>(cell, 0.0f, t);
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

} // namespace waveiso
