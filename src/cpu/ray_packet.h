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
// a ray traced alone steps from plane to plane (render/cell_walk.h, LeafCellWalker). That walker
// takes the same planes' parameters and starts at its first cell's last entry plane, so the two
// give the same cells with the same segments, and the frames are bitwise those of rays traced
// alone (tests/cpp/test_ray_packet.cpp). Rays a block's list does not serve (another mirror
// mask, a direction parallel to an axis) are traced alone inside the packet, and so are, in a
// multiresolution frame, rays parallel to an axis in the coarsest level's cell space only.
//
// Where packets pay: where a row of eight rays shares its cells. The renderer traces a block in
// packets where a cell (of the finest level the block's list holds: finest_level) spans
// RenderSettings::packet_min_cell_pixels at the block's first entry (cell_pixels below);
// elsewhere its rays go alone.
//
// Multiresolution frames (render/trace_lod.h) trace packets too: a leaf of level l is walked in
// that level's cell space, where the rays alone walk it (trace_packet).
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
  int handed_over = 0; // lanes that went on alone with a coarse cell's piece open (tests count these)
};

// Where a packet takes a cell's transform: the exact method's per-cell steps
// (detail::transform_cell), or the tile's cache of them; and how
// it broadcasts the coefficients to the lanes, from either form the cache keeps. Null when the
// cell cannot hold the isovalue.
template <int D, Composition C, RootFinder F>
const TransformedCell<C, D, float>* packet_cell(const ExactMethod<D, C, F>&, const SceneView& s, const int (&c)[3],
                                                float iso, TransformedCell<C, D, float>& scratch) {
  return detail::transform_cell<D, C>(s, c, iso, scratch) ? &scratch : nullptr;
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

// A packet's scene: single-resolution, or multiresolution (Lod), whose level 0 holds the octree.
template <class Scene>
inline constexpr bool kLodScene = std::is_same_v<Scene, LodSceneView>;
inline const SceneView& level_scene(const SceneView& s, int) { return s; }
inline const SceneView& level_scene(const LodSceneView& s, int l) { return s.level[l]; }
inline int levels_of(const SceneView&) { return 1; }
inline int levels_of(const LodSceneView& s) { return s.levels; }

// The finest level a block's list holds (0 in a single-resolution scene): its cells are 2^level
// level-0 cells wide, for the renderer's choice of packets by cells on screen.
inline int finest_level(const SceneView&, const LeafList&) { return 0; }
inline int finest_level(const LodSceneView& s, const LeafList& list) {
  const OctreeView& tree = s.level[0].tree;
  int finest = s.levels - 1;
  for (int e = 0; e < list.count && finest > 0; ++e)
    finest = min_value(finest, int(tree.stop[tree.node_index(list.depth[e], list.leaf[0][e], list.leaf[1][e], list.leaf[2][e])]) - 1);
  return finest;
}

// The packet's rays in one level's cell space (render/trace_lod.h: level 0's scaled by 2^-l),
// computed with the operations of the rays alone there: the origin and each lane's direction,
// and their MirroredRay's origin and 1 / d, whose planes give the cells' segments.
struct LevelRays {
  float o[3], om[3]; // one origin for all lanes, and that origin in the mirrored frame
  Lanes d[3], rd[3];
};

// Multiresolution: each lane's piece not composed yet (LodRay's), in the lanes `pending`: the
// consecutive leaves that are parts of one cell (of level `level`, from `cell`), over the lane's
// [ta, tb].
struct LanePieces {
  int level[kPacketLanes] = {}, cell[kPacketLanes][3] = {};
  float ta[kPacketLanes] = {}, tb[kPacketLanes] = {};
  unsigned pending = 0;

  bool same(int k, int l, const int (&c)[3]) const {
    return level[k] == l && cell[k][0] == c[0] && cell[k][1] == c[1] && cell[k][2] == c[2];
  }
  void start(int k, int l, const int (&c)[3], float enter, float exit) {
    level[k] = l;
    for (int a = 0; a < 3; ++a) cell[k][a] = c[a];
    ta[k] = enter;
    tb[k] = exit;
  }
};

// Lane k of the packet on alone from list entry e (once at most kAloneLanes are left), over its
// [t_min, t_max] as the box clip gave it: the leaves of its own ListedLeafWalker from there, as
// trace_first_hit walks them; in a multiresolution scene with its open piece handed over.
template <class Scene, class Method>
void trace_lane_alone(const Scene& scene, const LeafList& list, int e, float t_min, float t_max, float iso,
                      const Method& method, const LanePieces& pieces, int k, RayPacket& p) {
  const SceneView& s = level_scene(scene, 0);
  const MirroredRay ray(p.o, p.d[k], float(s.tree.domain_cells()));
  ListedLeafWalker walker(list, ray, t_min, t_max, e);
  int leaf[3], depth;
  float enter, exit;
  if constexpr (kLodScene<Scene>) {
    detail::LodRay<Method> alone{scene, method, p.o, p.d[k], iso, p.hit[k]};
    if ((pieces.pending >> k & 1u) != 0) {
      ++p.handed_over;
      alone.piece_level = pieces.level[k];
      for (int a = 0; a < 3; ++a) alone.piece[a] = pieces.cell[k][a];
      alone.piece_a = pieces.ta[k];
      alone.piece_b = pieces.tb[k];
    }
    bool found = false;
    while (!found && walker.next_leaf(leaf, enter, exit, depth)) {
      int lo[3], hi[3];
      const int l = detail::lod_leaf_cells(scene, leaf, depth, lo, hi);
      found = alone.leaf(l, lo, hi, enter, exit);
    }
    if (!found) alone.finish();
    p.hit[k] = alone.hit;
  } else {
    while (walker.next_leaf(leaf, enter, exit, depth))
      if (detail::for_each_cell(s, ray, leaf, enter, exit, [&](const int (&c)[3], float ta, float tb) {
            return method.cell(s, c, p.o, p.d[k], ta, tb, iso, p.hit[k]);
          }))
        break;
  }
}

// The cells [lo, hi] of a leaf of a level of n cells per side, for the lanes `open` over the
// leaf's [enter, exit]: cell_fn(c, inside, cell's enter, cell's exit) for each cell that lanes of
// `open` cross (`inside`), in the lexicographic order of the mirrored frame. `open` is read
// again after each call: cell_fn clears the lanes that hit, and the walk ends when none is left.
//
// Each cell's [enter, exit] is box_interval's, taken axis by axis: the x slabs, then the y slabs
// of an x slab that open lanes cross, then the cells of such a column (max and min pick among
// the same finite planes, so the same values, up to the sign of a zero, which no plane's
// parameter has). A slab no open lane crosses is skipped with its cells, and the walk along an
// axis stops at the first slab that every open lane leaves the enclosing interval before
// entering: the planes grow with the index (rd > 0 in the mirrored frame).
template <class CellFn>
WAVEISO_INLINE void for_each_packet_cell(const LevelRays& r, const bool (&mirrored)[3], int n, const int (&lo)[3],
                          const int (&hi)[3], const packet::BoxInterval& leaf, const unsigned& open,
                          CellFn&& cell_fn) {
  int m_lo[3], m_hi[3]; // in the mirrored frame: m = c, or n - 1 - c
  for (int a = 0; a < 3; ++a) {
    m_lo[a] = mirrored[a] ? n - 1 - hi[a] : lo[a];
    m_hi[a] = mirrored[a] ? n - 1 - lo[a] : hi[a];
  }
  for (int mi = m_lo[0]; mi <= m_hi[0] && open != 0; ++mi) {
    const Lanes x0 = Lanes(float(mi) - r.om[0]) * r.rd[0];
    if ((packet::less_bits(x0, leaf.exit) & open) == 0) break;
    const Lanes ex = packet::max_lanes(x0, leaf.enter);
    const Lanes xx = packet::min_lanes(Lanes(float(mi + 1) - r.om[0]) * r.rd[0], leaf.exit);
    if ((packet::less_bits(ex, xx) & open) == 0) continue;
    for (int mj = m_lo[1]; mj <= m_hi[1] && open != 0; ++mj) {
      const Lanes y0 = Lanes(float(mj) - r.om[1]) * r.rd[1];
      if ((packet::less_bits(y0, xx) & open) == 0) break;
      const Lanes ey = packet::max_lanes(y0, ex);
      const Lanes xy = packet::min_lanes(Lanes(float(mj + 1) - r.om[1]) * r.rd[1], xx);
      if ((packet::less_bits(ey, xy) & open) == 0) continue;
      for (int mk = m_lo[2]; mk <= m_hi[2] && open != 0; ++mk) {
        const Lanes z0 = Lanes(float(mk) - r.om[2]) * r.rd[2];
        if ((packet::less_bits(z0, xy) & open) == 0) break;
        const packet::BoxInterval in = {packet::max_lanes(z0, ey),
                                        packet::min_lanes(Lanes(float(mk + 1) - r.om[2]) * r.rd[2], xy)};
        const unsigned inside = packet::less_bits(in.enter, in.exit) & open;
        if (inside == 0) continue;
        const int m[3] = {mi, mj, mk};
        int c[3];
        for (int a = 0; a < 3; ++a) c[a] = mirrored[a] ? n - 1 - m[a] : m[a];
        cell_fn(c, inside, in.enter, in.exit);
      }
    }
  }
}

// The first hits of the packet's rays for t in [t_start, t_end] (trace_first_hit's for each,
// bit for bit), walking `list` together where it serves them, each ray on its own where not.
//
// In a multiresolution scene a leaf of level l is walked in that level's cell space, as the ray
// alone walks it (LodRay, render/trace_lod.h), and so are its pieces: consecutive parts of one
// coarse cell are composed once, per lane, over that lane's entry to the first part and exit
// from the last. Each lane keeps its piece until a leaf that is not a part of the same cell
// opens to it; lanes whose pieces are the same cell compose it together.
template <class Scene, class Method>
void trace_packet(const Scene& scene, const LeafList& list, float t_start, float t_end, float iso,
                  const Method& method, RayPacket& p) {
  constexpr bool kLod = kLodScene<Scene>;
  const SceneView& s = level_scene(scene, 0);
  constexpr int D = Method::kDegree;
  const auto& exact = exact_of(method);
  using Exact = std::remove_cvref_t<decltype(exact)>;
  constexpr Composition C = Exact::kComposition;
  const int size = s.tree.domain_cells();
  const int coarsest = levels_of(scene) - 1;
  float dm[3][kPacketLanes], t_min[kPacketLanes], t_max[kPacketLanes];
  unsigned live = 0; // lanes walking the list together, not yet hit
  for (int l = 0; l < kPacketLanes; ++l) {
    // unused lanes: an empty interval and finite planes
    for (int a = 0; a < 3; ++a) dm[a][l] = 1.0f;
    t_min[l] = __builtin_huge_valf();
    t_max[l] = -__builtin_huge_valf();
    if (l >= p.lanes) continue;
    p.hit[l] = RayHit{};
    float lo = t_start, hi = t_end;
    if (!detail::clip_to_box<D>(s, p.o, p.d[l], lo, hi)) continue;
    const MirroredRay ray(p.o, p.d[l], float(size));
    bool alone = !list.serves(ray);
    if (!alone && coarsest > 0) { // parallel in a coarse level's space? then in the coarsest's
      const float scale = ldexpf(1.0f, -coarsest);
      alone = MirroredRay(scale * p.o, scale * p.d[l], float(size >> coarsest)).parallel;
    }
    if (alone) { // its own walk
      p.hit[l] = trace_first_hit(scene, p.o, p.d[l], t_start, t_end, iso, method, &list);
      continue;
    }
    for (int a = 0; a < 3; ++a) dm[a][l] = ray.d[a];
    t_min[l] = lo;
    t_max[l] = hi;
    live |= 1u << l;
  }
  if (live == 0) return;
  const unsigned walking = live; // the lanes whose hits are finished below
  bool mirrored[3];
  for (int a = 0; a < 3; ++a) mirrored[a] = (list.mask & (4 >> a)) != 0;
  const Lanes dmv[3] = {packet::load(dm[0]), packet::load(dm[1]), packet::load(dm[2])};
  LevelRays level_rays[kLod ? kMaxLodLevels : 1];
  unsigned have_rays = 0;
  auto rays_of = [&](int l) -> const LevelRays& {
    LevelRays& r = level_rays[l];
    if ((have_rays >> l & 1u) == 0) {
      have_rays |= 1u << l;
      const float scale = ldexpf(1.0f, -l);
      const Lanes scale_v(scale);
      for (int a = 0; a < 3; ++a) {
        r.o[a] = scale * p.o[a];
        r.om[a] = mirrored[a] ? float(size >> l) - r.o[a] : r.o[a];
        r.d[a] = mirrored[a] ? -(dmv[a] * scale_v) : dmv[a] * scale_v;
        r.rd[a] = Lanes(1.0f) / (dmv[a] * scale_v);
      }
    }
    return r;
  };
  const Lanes t_minv = packet::load(t_min), t_maxv = packet::load(t_max);
  const int b = s.tree.leaf_cells;

  // Cell c of level l for the lanes `inside`, each over its [enter, exit]: the exact method's
  // steps, its per-ray ones in the lanes; a lane's first root is its hit.
  unsigned open = 0; // the lanes in the current list entry, not hit yet
  auto compose_cell = [&](int l, const int (&c)[3], unsigned inside, const Lanes& enter, const Lanes& exit) {
    const SceneView& ls = level_scene(scene, l);
    const LevelRays& r = rays_of(l);
    TransformedCell<C, D, float> scratch;
    const auto* t = packet_cell(method, ls, c, iso, scratch);
    if (t == nullptr) return;
    auto find_root = [&](int k, const Bernstein<3 * D, float>& g) {
      const RootResult<float> root = find_first_root<Exact::kRootFinder>(g, exact.roots);
      if (!root.hit()) return;
      const float ta = packet::lane(enter, k), tb = packet::lane(exit, k);
      detail::set_hit(p.hit[k], ta + root.s * (tb - ta), c);
      p.hit[k].level = l;
      open &= ~(1u << k);
      live &= ~(1u << k);
    };
    if (__builtin_popcount(inside) <= kComposeAloneLanes<D>) { // each lane by the scalar code
      for (unsigned rest = inside; rest != 0; rest &= rest - 1u) {
        const int k = __builtin_ctz(rest);
        const float ta = packet::lane(enter, k), tb = packet::lane(exit, k);
        const Vec3<float> d{packet::lane(r.d[0], k), packet::lane(r.d[1], k), packet::lane(r.d[2], k)};
        find_root(k, compose_one(method, *t, detail::cell_segment({r.o[0], r.o[1], r.o[2]}, d, ta, tb, c)));
      }
      return;
    }
    // the segments' local coordinates (cell_segment's operations) and the composition, the
    // cell's transform broadcast to the lanes
    CellSegment<Lanes> seg;
    const Lanes zero(0.0f), one(1.0f);
    for (int a = 0; a < 3; ++a) {
      const Lanes o(r.o[a]), corner{float(c[a])}; // braces: corner(float(c[a])) declares a function
      seg.u0[a] = packet::min_lanes(packet::max_lanes((o + enter * r.d[a]) - corner, zero), one);
      seg.u1[a] = packet::min_lanes(packet::max_lanes((o + exit * r.d[a]) - corner, zero), one);
    }
    TransformedCell<C, D, Lanes> tl;
    broadcast(*t, tl);
    const Bernstein<3 * D, Lanes> g = compose_transformed<C, D, Lanes>(tl, seg, zero);
    unsigned candidates = inside & ~packet::hull_rejects_bits(g);
    while (candidates != 0) {
      const int k = __builtin_ctz(candidates);
      candidates &= candidates - 1u;
      Bernstein<3 * D, float> gk;
      for (int m = 0; m <= 3 * D; ++m) gk[m] = packet::lane(g[m], k);
      find_root(k, gk);
    }
  };

  LanePieces pieces; // multiresolution only
  auto compose_pieces = [&](unsigned lanes) { // the lanes' pieces, those of one cell together
    pieces.pending &= ~lanes;
    while (lanes != 0) {
      const int k0 = __builtin_ctz(lanes);
      unsigned same = 0;
      for (unsigned rest = lanes; rest != 0; rest &= rest - 1u) {
        const int k = __builtin_ctz(rest);
        if (pieces.same(k, pieces.level[k0], pieces.cell[k0])) same |= 1u << k;
      }
      lanes &= ~same;
      const Lanes enter = packet::load(pieces.ta), exit = packet::load(pieces.tb);
      same &= packet::less_bits(enter, exit);
      if (same != 0) compose_cell(pieces.level[k0], pieces.cell[k0], same, enter, exit);
    }
  };

  for (int e = 0; e < list.count && live != 0; ++e) {
    if (__builtin_popcount(live) <= kAloneLanes) { // the last rays go on alone from here
      for (unsigned rest = live; rest != 0; rest &= rest - 1u) {
        const int k = __builtin_ctz(rest);
        trace_lane_alone(scene, list, e, t_min[k], t_max[k], iso, method, pieces, k, p);
      }
      live = pieces.pending = 0;
      break;
    }
    const LevelRays& r0 = rays_of(0);
    float box_lo[3], box_hi[3];
    for (int a = 0; a < 3; ++a) {
      box_lo[a] = list.lo[a][e];
      box_hi[a] = list.hi[a][e];
    }
    const packet::BoxInterval leaf = packet::box_interval(box_lo, box_hi, r0.om, r0.rd, t_minv, t_maxv);
    open = packet::less_bits(leaf.enter, leaf.exit) & live;
    if (open == 0) continue;
    // the leaf's level and cells of that level
    int l = 0, lo[3], hi[3];
    if constexpr (kLod) {
      const int leaf_e[3] = {list.leaf[0][e], list.leaf[1][e], list.leaf[2][e]};
      l = detail::lod_leaf_cells(scene, leaf_e, list.depth[e], lo, hi);
      const bool part = detail::part_of_cell(l, lo, hi);
      unsigned continued = 0; // lanes whose piece this part continues
      for (unsigned rest = part ? open & pieces.pending : 0u; rest != 0; rest &= rest - 1u) {
        const int k = __builtin_ctz(rest);
        if (!pieces.same(k, l, lo)) continue;
        pieces.tb[k] = packet::lane(leaf.exit, k);
        continued |= 1u << k;
      }
      open &= ~continued;
      compose_pieces(open & pieces.pending); // the pieces this leaf ends
      if (part) { // a new piece for each other open lane
        for (unsigned rest = open; rest != 0; rest &= rest - 1u) {
          const int k = __builtin_ctz(rest);
          pieces.start(k, l, lo, packet::lane(leaf.enter, k), packet::lane(leaf.exit, k));
        }
        pieces.pending |= open;
        continue;
      }
      if (open == 0) continue;
    } else {
      for (int a = 0; a < 3; ++a) {
        lo[a] = list.leaf[a][e] * b;
        hi[a] = min_value(lo[a] + b - 1, s.cells[a] - 1);
      }
    }
    for_each_packet_cell(rays_of(l), mirrored, size >> l, lo, hi, leaf, open,
                         [&](const int (&c)[3], unsigned inside, const Lanes& enter, const Lanes& exit) {
                           compose_cell(l, c, inside, enter, exit);
                         });
  }
  if (pieces.pending != 0) compose_pieces(pieces.pending); // the walk ended inside them
  for (int l = 0; l < p.lanes; ++l) {
    if ((walking >> l & 1u) == 0 || !p.hit[l].hit) continue;
    if constexpr (kLod)
      detail::finish_lod_hit<D>(scene, p.o, p.d[l], iso, p.hit[l]);
    else
      detail::finish_hit<D>(s, p.o, p.d[l], iso, p.hit[l]);
  }
}

#endif

} // namespace waveiso::cpu
