// Eight rays of a block traced together over the block's leaf list (CPU only).
//
// A block's leaf list (accel/leaf_list.h) is in front-to-back order for every ray with its
// mirror mask, and so is, inside one leaf, the lexicographic order of its cells in the mirrored
// frame: along a ray whose direction components are all >= 0 each cell index only grows, so a
// cell the ray meets earlier is earlier in that order. Eight rays can therefore walk the same
// list and the same cells in lockstep, each lane stopping at its own first hit, and the work
// that does not depend on the ray is done once for all eight: a cell's gather, its B-spline
// range test and its basis transform. What depends on the ray runs in the lanes of 8-wide
// vectors: each list entry's and each cell's [enter, exit] (MirroredRay::t of its planes, as
// the rays' own walks compute them), the composition along the segment (the scalar code's
// operations in its order, on Lanes) and the convex-hull test of its result. Only the lanes
// whose polynomial can hold a root call the root finder, one at a time. A tri-cubic cell that
// few of the rays cross is composed for each of them by the scalar code (kComposeAloneLanes).
//
// Per lane, a cell's segment is the slab test of its box, clipped to the leaf's interval, where
// a ray traced alone steps from plane to plane (render/trace.h, LeafCellWalker). That walker
// takes the same planes' parameters and starts at its first cell's last entry plane, so the two
// give the same cells with the same segments, and the frames are bitwise those of rays traced
// alone (tests/cpp/test_ray_packet.cpp). Rays a block's list does not serve (another mirror
// mask, a direction parallel to an axis) are traced alone inside the packet.
//
// Where packets pay: where a row of eight rays shares its cells. The renderer traces a block in
// packets where a cell at the block's first leaf spans RenderSettings::packet_min_cell_pixels
// (cell_pixels below); elsewhere its rays go alone.
//
// Multiresolution frames (render/trace_lod.h) trace packets in the blocks whose listed leaves
// are all of level 0, where a ray's walk is the single-resolution one over level 0's scene
// (the blocks of a coarser level trace alone).
#pragma once

#include <type_traits>

#include "transformed_cell_cache.h"
#include "waveiso/accel/leaf_list.h"
#include "waveiso/render/trace.h"
#include "waveiso/render/trace_lod.h"

namespace waveiso::cpu {

#if defined(__GNUC__) && !defined(__CUDACC__)
#define WAVEISO_HAVE_RAY_PACKETS 1

inline constexpr int kPacketLanes = 8;
// A packet's rays walk together while more than this many of them have no hit yet; the rest
// go on alone from that entry of the list (a packet would walk on for its one slowest ray).
inline constexpr int kAloneLanes = 1;
// A cell that at most this many of a packet's open rays cross is composed for each of them by
// the scalar code instead of in the lanes: a degree-9 composition of 8 lanes costs about three
// scalar ones (which use compose_sb2_simd.h), and with 3 packets of tri-cubic rays on the 256³
// scans went from 1.02-1.09 of the rays' time alone to 0.93-0.95 (every block in packets; 0, 1,
// 2, 3 and 8 measured). Degrees 1 and 2 compose cheaply, and 0 measured best or even there.
template <int D>
inline constexpr int kComposeAloneLanes = D == 3 ? 3 : 0;

// Pixels a cell spans at distance t from the eye (world units), at the image centre: about 13
// on Bucky in the Table 3 view, 3.3 on hydrogen, 1.7 on the 256³ scans. Packets of the scans'
// rays took 0.83-0.94 of the rays' time alone where cells spanned 1.7 pixels, 0.90-0.99 at 1.3,
// 0.96-1.03 at 1, 1.03-1.09 at 0.84 (render_bench's table of packets by cell size).
inline double cell_pixels(const CameraFrame& cam, Vec3<double> inv_spacing, double t) {
  const double cell = 1.0 / max_value(inv_spacing.x, max_value(inv_spacing.y, inv_spacing.z));
  const double pixel = t * 2.0 * cam.scale_y / cam.height;
  return pixel > 0.0 ? cell / pixel : __builtin_huge_val();
}

// Eight floats as one scalar type for the generic composition templates: + - * / and
// construction from a number.
struct Lanes {
  typedef float Raw __attribute__((vector_size(4 * kPacketLanes)));
  Raw v;
  Lanes() = default;
  Lanes(const Raw& r) : v(r) {}
  explicit Lanes(float x) : v(Raw{x, x, x, x, x, x, x, x}) {} // not Raw{} + x: keeps a -0
  explicit Lanes(int x) : Lanes(float(x)) {}
  explicit Lanes(double x) : Lanes(float(x)) {}
};
inline Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(a.v + b.v); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(a.v - b.v); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(a.v * b.v); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(a.v / b.v); }
inline Lanes operator-(const Lanes& a) { return Lanes(-a.v); }

namespace packet {

// max_value and min_value lane by lane, with their selects (a > b ? a : b, a < b ? a : b)
inline Lanes max_lanes(const Lanes& a, const Lanes& b) { return Lanes(a.v > b.v ? a.v : b.v); }
inline Lanes min_lanes(const Lanes& a, const Lanes& b) { return Lanes(a.v < b.v ? a.v : b.v); }

// Lane masks: all ones where a lane's comparison holds (GCC's vector comparison), and as bits.
typedef int Mask __attribute__((vector_size(4 * kPacketLanes)));
inline Mask less_mask(const Lanes& a, const Lanes& b) { return a.v < b.v; }

// bit l set where lane l of m is set: one movmskps per half on x86 (SSE, so in the baseline
// code and the AVX2 twins alike); the lane-by-lane loop below took 14 % of a tri-linear frame.
inline unsigned bits(const Mask& m) {
#if defined(__SSE__)
  typedef float Half __attribute__((vector_size(16)));
  Half half[2]; // by memcpy, which GCC of any version turns into register moves
  __builtin_memcpy(half, &m, sizeof m);
  return unsigned(__builtin_ia32_movmskps(half[0])) | unsigned(__builtin_ia32_movmskps(half[1])) << 4;
#else
  int lane[kPacketLanes]; // from an array: GCC 12's UBSan misreads a vector's lane index
  __builtin_memcpy(lane, &m, sizeof m);
  unsigned r = 0;
  for (int l = 0; l < kPacketLanes; ++l) r |= (lane[l] != 0 ? 1u : 0u) << l;
  return r;
#endif
}

// bit l set where lane l of a is below lane l of b
inline unsigned less_bits(const Lanes& a, const Lanes& b) { return bits(less_mask(a, b)); }

inline float lane(const Lanes& v, int l) {
  float x[kPacketLanes];
  __builtin_memcpy(x, &v.v, sizeof v.v);
  return x[l];
}

inline Lanes load(const float (&x)[kPacketLanes]) {
  Lanes r;
  __builtin_memcpy(&r.v, x, sizeof r.v);
  return r;
}

// convex_hull_rejects (roots/root_result.h) lane by lane, as bits: every root finder's first
// test, so a lane it rejects is one whose finder would find nothing.
template <int N>
unsigned hull_rejects_bits(const Bernstein<N, Lanes>& g) {
  const Lanes zero(0.0f);
  Mask pos = less_mask(zero, g[0]), neg = less_mask(g[0], zero);
  for (int m = 1; m <= N; ++m) {
    pos &= less_mask(zero, g[m]);
    neg &= less_mask(g[m], zero);
  }
  return bits(pos | neg);
}

// The rays' [enter, exit] for the box [lo, hi] of the mirrored frame (cells), clipped to
// [t_min, t_max]: ListedLeafWalker's operations in its order, with the box's planes taken once
// for all lanes.
struct BoxInterval {
  Lanes enter, exit;
};

inline BoxInterval box_interval(const float (&lo)[3], const float (&hi)[3], const float (&o)[3],
                                const Lanes (&rd)[3], const Lanes& t_min, const Lanes& t_max) {
  Lanes t0[3], t1[3];
  for (int a = 0; a < 3; ++a) {
    t0[a] = Lanes(lo[a] - o[a]) * rd[a];
    t1[a] = Lanes(hi[a] - o[a]) * rd[a];
  }
  const Lanes t0_max = max_lanes(t0[0], max_lanes(t0[1], t0[2]));
  const Lanes t1_min = min_lanes(t1[0], min_lanes(t1[1], t1[2]));
  return {max_lanes(t0_max, t_min), min_lanes(t1_min, t_max)};
}

} // namespace packet

// The packet: eight rays from one eye, their state and their hits.
struct RayPacket {
  Vec3<float> o;               // the shared origin, cell space
  Vec3<float> d[kPacketLanes]; // directions, cell space
  int lanes = kPacketLanes;    // rays in use (fewer at a block's right edge)
  RayHit hit[kPacketLanes];
};

// Where a packet takes a cell's transform: the exact method's own steps (gather f - iso, the
// B-spline range, the transform and the Bernstein range), or the tile's cache of them; and how
// it broadcasts the coefficients to the lanes, from either form the cache keeps. Null when the
// cell cannot hold the isovalue.
template <int D, Composition C, RootFinder F>
const TransformedCell<C, D, float>* packet_cell(const ExactMethod<D, C, F>&, const SceneView& s, const int (&c)[3],
                                                float iso, TransformedCell<C, D, float>& scratch) {
  const BSplineCell<D, float> cell = gather_cell<D, float>(s.grid, c[0], c[1], c[2], iso);
  return may_contain(cell, 0.0f) && transform_if_may_contain<C>(cell, 0.0f, scratch) ? &scratch : nullptr;
}

template <int D, Composition C, RootFinder F, int E>
const CachedCell<C, D>* packet_cell(const CachedExactMethod<D, C, F, E>& m, const SceneView& s, const int (&c)[3],
                                    float iso, TransformedCell<C, D, float>&) {
  return m.cache->find(s, c, iso);
}

template <Basis B, int D>
void broadcast(const Trivariate<B, D, float>& t, Trivariate<B, D, Lanes>& out) {
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) out.c[i][j][k] = Lanes(t.c[i][j][k]);
}

#ifdef WAVEISO_HAVE_SIMD_SB2
template <int D>
void broadcast(const LaneCell<D>& t, ScaledBernsteinCell<D, Lanes>& out) {
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) out.c[i][j][k] = Lanes(t.c[j][k][i]);
}
#endif

// One ray's composition of a cell from its transform: the scalar code of the ray traced alone
// (ExactMethod::cell's, CachedExactMethod::compose), so the same polynomial as that ray's.
template <int D, Composition C, RootFinder F>
Bernstein<3 * D, float> compose_one(const ExactMethod<D, C, F>&, const TransformedCell<C, D, float>& t,
                                    const CellSegment<float>& seg) {
  return compose_transformed<C, D>(t, seg, 0.0f);
}

template <int D, Composition C, RootFinder F, int E>
Bernstein<3 * D, float> compose_one(const CachedExactMethod<D, C, F, E>&, const CachedCell<C, D>& t,
                                    const CellSegment<float>& seg) {
  return CachedExactMethod<D, C, F, E>::compose(t, seg);
}

template <int D, Composition C, RootFinder F>
const ExactMethod<D, C, F>& exact_of(const ExactMethod<D, C, F>& m) { return m; }
template <int D, Composition C, RootFinder F, int E>
const ExactMethod<D, C, F>& exact_of(const CachedExactMethod<D, C, F, E>& m) { return m.exact; }

// The methods that trace packets: the exact method, with or without the cell cache.
template <class Method>
inline constexpr bool kPacketMethod = false;
template <int D, Composition C, RootFinder F>
inline constexpr bool kPacketMethod<ExactMethod<D, C, F>> = true;
template <int D, Composition C, RootFinder F, int E>
inline constexpr bool kPacketMethod<CachedExactMethod<D, C, F, E>> = true;

// The scene a packet walks: a single-resolution one, or level 0 of a multiresolution one.
inline const SceneView& packet_scene(const SceneView& s) { return s; }
inline const SceneView& packet_scene(const LodSceneView& s) { return s.level[0]; }

// Whether packets may walk the block's list: in a multiresolution scene, where every listed leaf
// is of level 0.
inline bool packets_walk(const SceneView&, const LeafList&) { return true; }
inline bool packets_walk(const LodSceneView& s, const LeafList& list) {
  const OctreeView& tree = s.level[0].tree;
  for (int e = 0; e < list.count; ++e)
    if (tree.stop[tree.node_index(list.depth[e], list.leaf[0][e], list.leaf[1][e], list.leaf[2][e])] != 1)
      return false;
  return true;
}

// The first hits of the packet's rays for t in [t_start, t_end] (trace_first_hit's for each,
// bit for bit), walking `list` together where it serves them (packets_walk must hold), each ray
// on its own where not.
template <class Scene, class Method>
void trace_packet(const Scene& scene, const LeafList& list, float t_start, float t_end, float iso,
                  const Method& method, RayPacket& p) {
  const SceneView& s = packet_scene(scene);
  constexpr int D = Method::kDegree;
  const auto& exact = exact_of(method);
  using Exact = std::remove_cvref_t<decltype(exact)>;
  constexpr Composition C = Exact::kComposition;
  const float size = float(s.tree.domain_cells());
  float om[3] = {0, 0, 0}; // the origin in the mirrored frame: one mask, so one for all lanes
  float rd[3][kPacketLanes], d[3][kPacketLanes], t_min[kPacketLanes], t_max[kPacketLanes];
  unsigned live = 0; // lanes walking the list together, not yet hit
  for (int l = 0; l < kPacketLanes; ++l) {
    // unused lanes: an empty interval and finite planes
    for (int a = 0; a < 3; ++a) {
      rd[a][l] = 1.0f;
      d[a][l] = 0.0f;
    }
    t_min[l] = __builtin_huge_valf();
    t_max[l] = -__builtin_huge_valf();
    if (l >= p.lanes) continue;
    p.hit[l] = RayHit{};
    float lo = t_start, hi = t_end;
    if (!detail::clip_to_box<D>(s, p.o, p.d[l], lo, hi)) continue;
    const MirroredRay ray(p.o, p.d[l], size);
    if (!list.serves(ray)) { // its own walk
      p.hit[l] = trace_first_hit(scene, p.o, p.d[l], t_start, t_end, iso, method, nullptr);
      continue;
    }
    for (int a = 0; a < 3; ++a) {
      rd[a][l] = ray.rd[a];
      d[a][l] = p.d[l][a];
      om[a] = ray.o[a];
    }
    t_min[l] = lo;
    t_max[l] = hi;
    live |= 1u << l;
  }
  if (live == 0) return;
  const unsigned walking = live; // the lanes whose hits are finished below
  const Lanes rdv[3] = {packet::load(rd[0]), packet::load(rd[1]), packet::load(rd[2])};
  const Lanes dv[3] = {packet::load(d[0]), packet::load(d[1]), packet::load(d[2])};
  const Lanes t_minv = packet::load(t_min), t_maxv = packet::load(t_max);
  const int b = s.tree.leaf_cells;
  bool mirrored[3];
  for (int a = 0; a < 3; ++a) mirrored[a] = (list.mask & (4 >> a)) != 0;

  for (int e = 0; e < list.count && live != 0; ++e) {
    if (__builtin_popcount(live) <= kAloneLanes) { // the last rays go on alone from here
      for (unsigned rest = live; rest != 0; rest &= rest - 1u) {
        const int l = __builtin_ctz(rest);
        const MirroredRay ray(p.o, p.d[l], size);
        ListedLeafWalker walker(list, ray, t_min[l], t_max[l], e);
        int leaf[3], depth;
        float enter, exit;
        while (walker.next_leaf(leaf, enter, exit, depth))
          if (detail::for_each_cell(s, ray, leaf, enter, exit, [&](const int (&c)[3], float ta, float tb) {
                return method.cell(s, c, p.o, p.d[l], ta, tb, iso, p.hit[l]);
              }))
            break;
      }
      break;
    }
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = list.lo[a][e];
      hi[a] = list.hi[a][e];
    }
    const packet::BoxInterval leaf = packet::box_interval(lo, hi, om, rdv, t_minv, t_maxv);
    unsigned open = packet::less_bits(leaf.enter, leaf.exit) & live; // in the leaf, not hit yet
    if (open == 0) continue;
    // the leaf's cells in the mirrored frame's lexicographic order: m = c, or size - 1 - c
    int m_lo[3], m_hi[3];
    for (int a = 0; a < 3; ++a) {
      const int c_lo = list.leaf[a][e] * b, c_hi = min_value(c_lo + b - 1, s.cells[a] - 1);
      m_lo[a] = mirrored[a] ? int(size) - 1 - c_hi : c_lo;
      m_hi[a] = mirrored[a] ? int(size) - 1 - c_lo : c_hi;
    }
    // Each cell's [enter, exit] is box_interval's, taken axis by axis: the x slabs, then the y
    // slabs of an x slab that open lanes cross, then the cells of such a column (max and min pick
    // among the same finite planes, so the same values, up to the sign of a zero, which no plane's
    // parameter has). A slab no open lane crosses is skipped with its cells, and the walk along an
    // axis stops at the first slab that every open lane leaves the enclosing interval before
    // entering: the planes grow with the index (rd > 0 in the mirrored frame).
    for (int mi = m_lo[0]; mi <= m_hi[0] && open != 0; ++mi) {
      const Lanes x0 = Lanes(float(mi) - om[0]) * rdv[0];
      if ((packet::less_bits(x0, leaf.exit) & open) == 0) break;
      const Lanes ex = packet::max_lanes(x0, leaf.enter);
      const Lanes xx = packet::min_lanes(Lanes(float(mi + 1) - om[0]) * rdv[0], leaf.exit);
      if ((packet::less_bits(ex, xx) & open) == 0) continue;
      for (int mj = m_lo[1]; mj <= m_hi[1] && open != 0; ++mj) {
        const Lanes y0 = Lanes(float(mj) - om[1]) * rdv[1];
        if ((packet::less_bits(y0, xx) & open) == 0) break;
        const Lanes ey = packet::max_lanes(y0, ex);
        const Lanes xy = packet::min_lanes(Lanes(float(mj + 1) - om[1]) * rdv[1], xx);
        if ((packet::less_bits(ey, xy) & open) == 0) continue;
        for (int mk = m_lo[2]; mk <= m_hi[2] && open != 0; ++mk) {
          const Lanes z0 = Lanes(float(mk) - om[2]) * rdv[2];
          if ((packet::less_bits(z0, xy) & open) == 0) break;
          const packet::BoxInterval in = {packet::max_lanes(z0, ey),
                                          packet::min_lanes(Lanes(float(mk + 1) - om[2]) * rdv[2], xy)};
          const unsigned inside = packet::less_bits(in.enter, in.exit) & open;
          if (inside == 0) continue;
          const int m[3] = {mi, mj, mk};
          int c[3];
          for (int a = 0; a < 3; ++a) c[a] = mirrored[a] ? int(size) - 1 - m[a] : m[a];
          TransformedCell<C, D, float> scratch;
          const auto* t = packet_cell(method, s, c, iso, scratch);
          if (t == nullptr) continue;
          // lane l's first root of its polynomial g along the cell, if any: its hit
          auto find_root = [&](int l, const Bernstein<3 * D, float>& g) {
            const RootResult<float> r = find_first_root<Exact::kRootFinder>(g, exact.roots);
            if (!r.hit()) return;
            const float ta = packet::lane(in.enter, l), tb = packet::lane(in.exit, l);
            detail::set_hit(p.hit[l], ta + r.s * (tb - ta), c);
            open &= ~(1u << l);
            live &= ~(1u << l);
          };
          if (__builtin_popcount(inside) <= kComposeAloneLanes<D>) { // each lane by the scalar code
            for (unsigned rest = inside; rest != 0; rest &= rest - 1u) {
              const int l = __builtin_ctz(rest);
              const float ta = packet::lane(in.enter, l), tb = packet::lane(in.exit, l);
              find_root(l, compose_one(method, *t, detail::cell_segment(p.o, p.d[l], ta, tb, c)));
            }
            continue;
          }
          // the segments' local coordinates (cell_segment's operations) and the composition,
          // the cell's transform broadcast to the lanes
          CellSegment<Lanes> seg;
          const Lanes zero(0.0f), one(1.0f);
          for (int a = 0; a < 3; ++a) {
            const Lanes o(p.o[a]), corner(float(c[a]));
            seg.u0[a] = packet::min_lanes(packet::max_lanes((o + in.enter * dv[a]) - corner, zero), one);
            seg.u1[a] = packet::min_lanes(packet::max_lanes((o + in.exit * dv[a]) - corner, zero), one);
          }
          TransformedCell<C, D, Lanes> tl;
          broadcast(*t, tl);
          const Bernstein<3 * D, Lanes> g = compose_transformed<C, D, Lanes>(tl, seg, zero);
          unsigned candidates = inside & ~packet::hull_rejects_bits(g);
          while (candidates != 0) {
            const int l = __builtin_ctz(candidates);
            candidates &= candidates - 1u;
            Bernstein<3 * D, float> gl;
            for (int k = 0; k <= 3 * D; ++k) gl[k] = packet::lane(g[k], l);
            find_root(l, gl);
          }
        }
      }
    }
  }
  for (int l = 0; l < p.lanes; ++l)
    if ((walking >> l & 1u) != 0 && p.hit[l].hit) detail::finish_hit<D>(s, p.o, p.d[l], iso, p.hit[l]);
}

#endif

} // namespace waveiso::cpu
