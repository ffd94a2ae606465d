// Benchmark inputs: cells of a real volume and random ray segments through them.
//
// A cell's (D+1)^3 B-spline coefficients are gathered as DESIGN §1 says (first coefficient index
// i - D/2 per axis, indices clamped to the array). Only *active* cells are kept, those whose
// coefficient range contains the isovalue: exactly the cells that empty-space skipping lets
// through to composition and root finding (DESIGN §5), so the inputs are what a renderer feeds
// these kernels.
#pragma once

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "rng.h"
#include "volume.h"
#include "waveiso/poly/compose.h"
#include "waveiso/spline/cell.h"

namespace waveiso::bench {

template <int D>
struct CellSample {
  BSplineCell<D, float> cell;
  CellSegment<float> seg;
};

// Cell (ci, cj, ck): for odd D the cell [i, i+1], for even D the cell [i-1/2, i+1/2] per axis.
template <int D>
BSplineCell<D, float> gather_cell(const Volume& v, int ci, int cj, int ck) {
  BSplineCell<D, float> cell{};
  constexpr int o = kFirstCoefficientOffset<D>;
  for (int a = 0; a <= D; ++a)
    for (int b = 0; b <= D; ++b)
      for (int c = 0; c <= D; ++c) cell.c[a][b][c] = v.at(ci + o + a, cj + o + b, ck + o + c);
  return cell;
}

template <int D>
bool is_active(const BSplineCell<D, float>& cell, float iso) {
  const float* first = &cell.c[0][0][0];
  const auto [lo, hi] = std::minmax_element(first, first + (D + 1) * (D + 1) * (D + 1));
  return *lo <= iso && iso <= *hi;
}

// A random line through the unit cell, clipped to it: a uniform point inside, a uniform
// direction, entry and exit on the cell's boundary. One segment in four starts at the inner point
// instead (a ray whose eye is inside the cell: close-up views, DESIGN §1).
inline CellSegment<float> random_segment(Rng& rng) {
  double p[3], d[3]; // the direction need not be normalised: the segment is parametrised by s
  for (int a = 0; a < 3; ++a) {
    p[a] = rng.uniform();
    d[a] = rng.normal();
  }
  double t_in = -1e300, t_out = 1e300; // slab clipping against [0, 1]^3
  for (int a = 0; a < 3; ++a) {
    const double t0 = (0.0 - p[a]) / d[a], t1 = (1.0 - p[a]) / d[a];
    t_in = std::max(t_in, std::min(t0, t1));
    t_out = std::min(t_out, std::max(t0, t1));
  }
  if (rng.uniform() < 0.25) t_in = 0.0;
  CellSegment<float> seg{};
  for (int a = 0; a < 3; ++a) {
    seg.u0[a] = static_cast<float>(std::clamp(p[a] + t_in * d[a], 0.0, 1.0));
    seg.u1[a] = static_cast<float>(std::clamp(p[a] + t_out * d[a], 0.0, 1.0));
  }
  return seg;
}

// `count` active cells of `v` at its isovalue, each with a random segment. Cells are drawn
// uniformly among the volume's cells (repeats allowed), so frequent kinds of cells are frequent.
// Throws if the isovalue leaves (almost) no cell active.
template <int D>
std::vector<CellSample<D>> active_samples(const Volume& v, std::size_t count, Rng& rng) {
  const int shrink = (D % 2 == 1) ? 1 : 0; // odd D: cells between samples, one fewer per axis
  std::vector<CellSample<D>> out;
  out.reserve(count);
  for (std::size_t tries = 0; out.size() < count; ++tries) {
    if (tries > 10000 * (count + 1)) throw std::runtime_error("no active cells at this isovalue");
    const int i = static_cast<int>(rng.index(static_cast<std::size_t>(v.nx - shrink)));
    const int j = static_cast<int>(rng.index(static_cast<std::size_t>(v.ny - shrink)));
    const int k = static_cast<int>(rng.index(static_cast<std::size_t>(v.nz - shrink)));
    const BSplineCell<D, float> cell = gather_cell<D>(v, i, j, k);
    if (is_active<D>(cell, v.iso)) out.push_back({cell, random_segment(rng)});
  }
  return out;
}

} // namespace waveiso::bench
