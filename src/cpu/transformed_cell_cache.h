// A per-tile memo of the per-cell work of the exact method (CPU only).
//
// Neighbouring rays of a screen tile cross the same cells, and for each of them ExactMethod
// gathers the (D+1)^3 coefficients, tests their B-spline range, transforms them (poly/compose.h
// transform_if_may_contain) and tests the Bernstein range, all independent of the ray. The cache
// keeps that outcome per cell for the rays of one tile: whether the cell is rejected, or its
// transformed coefficients. A hit then costs only the ray's composition and root finding.
//
// Why this is not per-cell polynomial storage in the scene: the scene stays the coefficient grid
// and the octree's value ranges; the cache is a fixed-size scratch array on the rendering
// thread's stack (kEntries entries, sizeof(TransformedCellCache) bytes whatever the volume),
// filled by the same on-the-fly transform and dropped after the tile. One cache serves one tile
// of one frame, i.e. one isovalue; its key is the cell index and the coefficient grid the cell
// is read from, so that a multiresolution frame's levels (render/trace_lod.h, one grid per
// wavelet level) share it without mixing their cells.
//
// Results are bitwise those of ExactMethod: a hit returns what the same function computed from
// the same inputs (detail::transform_cell and poly/compose.h's compose_transformed: the two steps
// of compose_bernstein_if_may_contain), and the cache's contents never depend on another tile or
// thread. The CUDA kernels keep ExactMethod: per-thread arrays of this size would live in local
// memory there.
#pragma once

#include <cstdint>
#include <type_traits>

#include "compose_sb2_simd.h"
#include "waveiso/render/trace.h"

namespace waveiso::cpu {

// Entries per cache, by the hit rates of bench/render_bench's transformed-cell cache table: on the
// tri-cubic Bucky frame 91 / 97 / 98 % at 256 / 512 / 1024 entries, on the foot 64 / 69 / 73 %
// (whose bound is the cells each tile sees only once). 512 tri-cubic entries are 137 KiB.
inline constexpr int kCellCacheEntries = 512;

// The form in which the cache keeps a cell that passes: what CachedExactMethod::compose reads,
// the lane layout of the vector composition where there is one (compose_sb2_simd.h).
#ifdef WAVEISO_HAVE_SIMD_SB2
template <Composition C, int D>
using CachedCell = std::conditional_t<C == Composition::kSB2 && D >= 2, LaneCell<D>, TransformedCell<C, D, float>>;
#else
template <Composition C, int D>
using CachedCell = TransformedCell<C, D, float>;
#endif

template <Composition C, int D, int kEntries = kCellCacheEntries>
class TransformedCellCache {
  static_assert(kEntries > 0 && (kEntries & (kEntries - 1)) == 0, "a power of two");

 public:
  TransformedCellCache() {
    for (std::int64_t& k : key_) k = -1;
    for (const float*& g : grid_) g = nullptr;
  }

  // The transformed cell c of scene s (coefficients shifted by iso), or null when the cell is
  // rejected; computes and stores it on a miss, evicting whatever shared its slot.
  const CachedCell<C, D>* find(const SceneView& s, const int (&c)[3], float iso) {
    const std::int64_t key = (std::int64_t(c[2]) * s.cells[1] + c[1]) * s.cells[0] + c[0];
    // Fibonacci hashing: neighbouring cells land in different slots
    const int slot = int((std::uint64_t(key) * 0x9E3779B97F4A7C15ull) >> (64 - kLog2));
    if (key_[slot] != key || grid_[slot] != s.grid.data) {
      ++misses_;
      key_[slot] = key;
      grid_[slot] = s.grid.data;
      TransformedCell<C, D, float> t;
      pass_[slot] = detail::transform_cell<D, C>(s, c, iso, t);
      if (pass_[slot]) {
        if constexpr (std::is_same_v<CachedCell<C, D>, TransformedCell<C, D, float>>) cell_[slot] = t;
        else cell_[slot] = lane_cell(t);
      }
    }
    ++lookups_;
    return pass_[slot] ? &cell_[slot] : nullptr;
  }

  std::int64_t lookups() const { return lookups_; }
  std::int64_t misses() const { return misses_; }

 private:
  static constexpr int kLog2 = __builtin_ctz(unsigned(kEntries));
  std::int64_t key_[kEntries]; // linear cell index, -1: empty
  const float* grid_[kEntries]; // the grid it was read from (CoefficientGrid::data)
  bool pass_[kEntries];
  CachedCell<C, D> cell_[kEntries];
  std::int64_t lookups_ = 0, misses_ = 0;
};

// ExactMethod with the per-cell part taken from a cache (which outlives the method's use).
template <int D, Composition C, RootFinder F, int kEntries = kCellCacheEntries>
struct CachedExactMethod {
  static constexpr int kDegree = D;
  ExactMethod<D, C, F> exact;
  TransformedCellCache<C, D, kEntries>* cache;

  bool cell(const SceneView& s, const int (&c)[3], Vec3<float> o, Vec3<float> d, float ta,
            float tb, float iso, RayHit& out) const {
    const CachedCell<C, D>* t = cache->find(s, c, iso);
    if (t == nullptr) return false;
    // ExactMethod::cell's per-ray steps
    const CellSegment<float> seg = detail::cell_segment(o, d, ta, tb, c);
    const Bernstein<3 * D, float> g = compose(*t, seg);
    const RootResult<float> r = find_first_root<F>(g, exact.roots);
    if (!r.hit()) return false;
    detail::set_hit(out, ta + r.s * (tb - ta), c);
    return true;
  }

  // compose_transformed<C, D>, by vectors where compose_sb2_simd.h has them (the same result)
  static Bernstein<3 * D, float> compose(const CachedCell<C, D>& t, const CellSegment<float>& seg) {
    if constexpr (std::is_same_v<CachedCell<C, D>, TransformedCell<C, D, float>>)
      return compose_transformed<C, D>(t, seg, 0.0f);
    else
      return compose_sb2_simd<D>(t, seg);
  }
};

} // namespace waveiso::cpu
