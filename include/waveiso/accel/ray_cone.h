// The octree walked once for a bundle of rays instead of once per ray: screen-tile culling.
//
// All rays of a screen tile start at the eye and run inside the pyramid (the cone) spanned by
// the rays through the tile's four corners. Walking the octree once for the cone finds the
// traversal leaves that any of its rays can enter and whose range holds the isovalue; no ray of
// the tile can find its surface anywhere else. So:
//   - a cone that reaches no such leaf means every ray of the tile misses, with no walk at all;
//   - otherwise the leaves' distances from the eye bound each ray's search to [t_near, t_far],
//     and a ray's own walk (traverse.h) drops every node outside that interval at its level;
//     on the CPU, the walk's leaves also become the block's list, which its rays take instead
//     of walking (accel/leaf_list.h). Those rays then rely on the cone test alone: its slack
//     must exceed the rays' rounding of their mirrored origin (half an ulp of the larger of the
//     domain size and the eye's coordinates, 2.4e-4 cells at 4096).
// Per-ray walks through empty space were most of the large volumes' frame time (BENCHMARKS.md,
// Table 3: 50–68 % on the 256³ scans, where most rays meet no leaf with the isovalue).
//
// The answer is conservative, so a ray's first hit is unchanged: the side planes pass through
// the tile's pixel edges (half a pixel outside every pixel-centre ray), boxes are kept unless
// wholly outside a plane by more than cone_slack cells, and the interval handed to the rays is
// widened by ConeSpan's margins, which exceed the float rounding of the rays' own slab
// parameters. The renderer's frames are bitwise those without culling (tests/cpp/test_ray_cone.cpp).
#pragma once

#include "waveiso/accel/octree.h"
#include "waveiso/core/scalar.h"
#include "waveiso/math/vec3.h"
#include "waveiso/render/camera.h"

namespace waveiso {

// Cells: a box this close outside a plane is kept. Four times the rounding (half an ulp, at most
// x·2^-24) of the coordinates x the rays compute with, the eye's and the domain's, and at least
// 1e-3 (four times it at 4096).
WAVEISO_HD inline double cone_slack(const Vec3<double>& apex, int domain_cells) {
  const double eye = max_value(abs_value(apex.x), max_value(abs_value(apex.y), abs_value(apex.z)));
  return max_value(1e-3, (eye + domain_cells) * 0x1p-22);
}

// The cone in cell space, where the octree lives (node (l, i, j, k) covers [i·s, (i+1)·s) on x,
// s = domain_cells >> l). t, the ray parameter, is the world distance from the eye.
struct RayCone {
  Vec3<double> apex;      // the eye
  Vec3<double> normal[4]; // unit inward normals of the side planes: p is inside iff all n·(p − apex) >= 0
  Vec3<double> spacing;   // world units per cell along each axis (distances in cells -> t)
  int mask = 0;           // the signs of its axis' direction as traverse.h's mirror mask
};

// Where a cone's rays can hit: any = some leaf with the isovalue lies in the cone, and every such
// leaf lies within world distance [t_near, t_far] of the eye.
struct ConeSpan {
  bool any = false;
  double t_near = 0, t_far = 0;

  // The interval handed to the rays, widened against the rays' float arithmetic: a ray's slab
  // parameters carry relative errors of a few 1e-7 and absolute ones of an ulp of the domain's
  // coordinates (2.4e-4 cells at 4096); the margins are a thousand times that.
  WAVEISO_HD float ray_start(double cell_size) const {
    const double t = t_near * (1.0 - 1e-4) - 0.05 * cell_size;
    return t > 0.0 ? float(t) : 0.0f;
  }
  WAVEISO_HD float ray_end(double cell_size) const { return float(t_far * (1.0 + 1e-4) + 0.05 * cell_size); }
};

// The cone of the pixels in rows [r0, r1) and columns [c0, c1) of `cam`: the rays through the
// corners of that pixel rectangle (DESIGN §1 camera), mapped into cell space by
// cell = (world − origin) · inv_spacing + shift, whose apex `eye` the caller has computed
// exactly as its rays' origin.
WAVEISO_HD inline RayCone make_tile_cone(const CameraFrame& cam, Vec3<float> eye, Vec3<double> inv_spacing,
                                         int r0, int r1, int c0, int c1) {
  auto corner = [&](int r, int c) { // unnormalised, cell space
    const Vec3<double> w = cam.through(cam.edge_x(c), cam.edge_y(r));
    return Vec3<double>{w.x * inv_spacing.x, w.y * inv_spacing.y, w.z * inv_spacing.z};
  };
  const Vec3<double> u[4] = {corner(r0, c0), corner(r0, c1), corner(r1, c1), corner(r1, c0)};
  const Vec3<double> centre = u[0] + u[1] + u[2] + u[3];
  RayCone cone;
  cone.apex = {double(eye.x), double(eye.y), double(eye.z)};
  cone.spacing = {1.0 / inv_spacing.x, 1.0 / inv_spacing.y, 1.0 / inv_spacing.z};
  for (int k = 0; k < 4; ++k) {
    Vec3<double> n = normalize(cross(u[k], u[(k + 1) % 4]));
    if (dot(n, centre) < 0.0) n = -1.0 * n;
    cone.normal[k] = n;
  }
  for (int a = 0; a < 3; ++a)
    if (centre[a] < 0.0) cone.mask |= 4 >> a;
  return cone;
}

namespace detail {

// Whether the box [lo, hi] may meet the cone: it is dropped only when it lies wholly outside
// one side plane (its corner farthest along the inward normal is still outside).
WAVEISO_HD inline bool box_may_meet_cone(const RayCone& cone, const double (&lo)[3], const double (&hi)[3],
                                         double slack) {
  for (const Vec3<double>& n : cone.normal) {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) s += n[a] * ((n[a] >= 0.0 ? hi[a] : lo[a]) - cone.apex[a]);
    if (s < -slack) return false;
  }
  return true;
}

} // namespace detail

// Walks the nodes of `tree` that the cone may meet and whose range holds `iso`, and calls
// on_leaf(level, i, j, k, lo, hi) for each such leaf (lo, hi: its box in cells) in depth-first
// order with each node's children by increasing index in the frame mirrored by `mask`
// (traverse.h's convention: bit 4 >> a flips axis a, child bits 4 = x, 2 = y, 1 = z). Every ray
// whose direction has the signs that `mask` stands for meets leaves in this order: along such a
// ray each mirrored coordinate only grows, so among the children of a node it visits, each has
// the bits of those before it and more. Returns the leaves' ConeSpan.
template <class OnLeaf>
WAVEISO_HD inline ConeSpan walk_cone_leaves(const OctreeView& tree, const RayCone& cone, float iso,
                                            int mask, OnLeaf&& on_leaf) {
  struct Item {
    int level, i, j, k;
  };
  Item stack[7 * kMaxOctreeLevels + 1]; // depth first: at most 7 siblings wait per level
  int sp = 0;
  stack[sp++] = {0, 0, 0, 0};
  ConeSpan span;
  double near2 = 0.0, far2 = 0.0;
  const double slack = cone_slack(cone.apex, tree.domain_cells());
  while (sp > 0) {
    const Item n = stack[--sp];
    if (!tree.holds(n.level, n.i, n.j, n.k, iso)) continue;
    const double side = double(tree.domain_cells() >> n.level);
    const int idx[3] = {n.i, n.j, n.k};
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = idx[a] * side;
      hi[a] = lo[a] + side;
    }
    if (!detail::box_may_meet_cone(cone, lo, hi, slack)) continue;
    if (!tree.is_leaf(n.level, n.i, n.j, n.k)) {
      for (int mc = 7; mc >= 0; --mc) { // popped by increasing mirrored index
        const int c = mc ^ mask;
        stack[sp++] = {n.level + 1, 2 * n.i + ((c >> 2) & 1), 2 * n.j + ((c >> 1) & 1), 2 * n.k + (c & 1)};
      }
      continue;
    }
    on_leaf(n.level, n.i, n.j, n.k, lo, hi);
    double g2 = 0.0, f2 = 0.0; // squared world distances from the eye: nearest point, farthest corner
    for (int a = 0; a < 3; ++a) {
      const double e = cone.apex[a];
      const double gap = (e < lo[a] ? lo[a] - e : (e > hi[a] ? e - hi[a] : 0.0)) * cone.spacing[a];
      const double reach = (e - lo[a] > hi[a] - e ? e - lo[a] : hi[a] - e) * cone.spacing[a];
      g2 += gap * gap;
      f2 += reach * reach;
    }
    if (!span.any || g2 < near2) near2 = g2;
    if (!span.any || f2 > far2) far2 = f2;
    span.any = true;
  }
  if (span.any) {
    span.t_near = sqrt(near2);
    span.t_far = sqrt(far2);
  }
  return span;
}

// The leaves of `tree` whose range holds `iso` and that the cone may meet, as a ConeSpan.
WAVEISO_HD inline ConeSpan cone_leaf_span(const OctreeView& tree, const RayCone& cone, float iso) {
  return walk_cone_leaves(tree, cone, iso, 0, [](int, int, int, int, const double (&)[3], const double (&)[3]) {});
}

// The search interval shared by the rays of a screen block, or none (t_start > t_end: no ray of
// the block can hit).
struct BlockSpan {
  float t_start, t_end;
  WAVEISO_HD bool any() const { return t_start <= t_end; }
};

// The rays' interval from a cone's span: ConeSpan's margins, or none.
WAVEISO_HD inline BlockSpan block_span_of(const ConeSpan& span, Vec3<double> inv_spacing) {
  if (!span.any) return {__builtin_huge_valf(), -__builtin_huge_valf()};
  const double cell_size = 1.0 / min_value(inv_spacing.x, min_value(inv_spacing.y, inv_spacing.z));
  return {span.ray_start(cell_size), span.ray_end(cell_size)};
}

// The BlockSpan of the pixels in rows [r0, r1) and columns [c0, c1): the cone of make_tile_cone,
// walked by cone_leaf_span, widened by ConeSpan's margins. The CUDA cull kernel calls this and
// the CPU tiles block_leaves (leaf_list.h), which gives the same span, so that every backend
// culls alike.
WAVEISO_HD inline BlockSpan block_span(const OctreeView& tree, const CameraFrame& cam, Vec3<float> eye,
                                       Vec3<double> inv_spacing, float iso, int r0, int r1, int c0, int c1) {
  return block_span_of(cone_leaf_span(tree, make_tile_cone(cam, eye, inv_spacing, r0, r1, c0, c1), iso),
                       inv_spacing);
}

} // namespace waveiso
