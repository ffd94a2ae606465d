#include "octree.h"

#include "bernstein_range.h"
#include "dispatch.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace waveiso {

OctreeView Octree::view() const {
  OctreeView v = layout_;
  v.nodes = nodes_.data();
  return v;
}

void Octree::check_fits(const int (&n)[3]) const {
  int cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = cell_count(degree_, n[a]);
  OctreeView want;
  lay_out_octree(want, cells, layout_.leaf_cells, octree_levels_for(cells, layout_.leaf_cells));
  const int* have = layout_.leaves;
  if (want.levels != layout_.levels || want.leaves[0] != have[0] || want.leaves[1] != have[1] || want.leaves[2] != have[2])
    throw std::invalid_argument("octree of " + std::to_string(have[0]) + "x" + std::to_string(have[1]) + "x" +
                                std::to_string(have[2]) + " leaves, the volume needs " + std::to_string(want.leaves[0]) +
                                "x" + std::to_string(want.leaves[1]) + "x" + std::to_string(want.leaves[2]) +
                                " (octree built for another volume?)");
}

template <int D>
Octree Octree::build_for(const CoefficientGrid& g, int b) {
  Octree t;
  t.degree_ = D;
  int cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = cell_count<D>(g.n[a]);
  const int levels = octree_levels_for(cells, b);
  OctreeView& v = t.layout_;
  t.nodes_.assign(static_cast<std::size_t>(lay_out_octree(v, cells, b, levels)), MinMax{INFINITY, -INFINITY});

  // Leaves: the union of their cells' Bernstein coefficient ranges (bernstein_range.h); leaf
  // slabs are built in parallel, each by one thread.
  const int leaf_level = levels - 1;
  auto build_slab = [&](int lk) {
    for (int lj = 0; lj < v.leaves[1]; ++lj)
      for (int li = 0; li < v.leaves[0]; ++li) {
        const int leaf[3] = {li, lj, lk};
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
          lo[a] = leaf[a] * b;
          hi[a] = std::min(lo[a] + b, cells[a]) - 1;
        }
        t.nodes_[static_cast<std::size_t>(v.node_index(leaf_level, li, lj, lk))] = bernstein_range<D>(g, lo, hi);
      }
  };
  const int workers = std::clamp(int(std::thread::hardware_concurrency()), 1, v.leaves[2]);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers)); // rethrown once all have joined
  auto slabs_of = [&](int w) {
    try {
      for (int lk = w; lk < v.leaves[2]; lk += workers) build_slab(lk);
    } catch (...) {
      errors[static_cast<std::size_t>(w)] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < workers; ++w) threads.emplace_back(slabs_of, w);
  slabs_of(0);
  for (std::thread& th : threads) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  // Inner levels: the union of the children's ranges (those in the grid).
  for (int level = leaf_level - 1; level >= 0; --level)
    for (int k = 0; k < v.level_nodes(level, 2); ++k)
      for (int j = 0; j < v.level_nodes(level, 1); ++j)
        for (int i = 0; i < v.level_nodes(level, 0); ++i) {
          MinMax r{INFINITY, -INFINITY};
          for (int c = 0; c < 8; ++c) {
            const int ci = 2 * i + (c >> 2), cj = 2 * j + ((c >> 1) & 1), ck = 2 * k + (c & 1);
            if (!v.in_grid(level + 1, ci, cj, ck)) continue;
            const MinMax& m = t.nodes_[static_cast<std::size_t>(v.node_index(level + 1, ci, cj, ck))];
            r.lo = std::min(r.lo, m.lo);
            r.hi = std::max(r.hi, m.hi);
          }
          t.nodes_[static_cast<std::size_t>(v.node_index(level, i, j, k))] = r;
        }
  return t;
}

Octree Octree::build(const CoefficientGrid& grid, int degree, int leaf_cells) {
  if (leaf_cells < 1 || leaf_cells > kMaxLeafCells)
    throw std::invalid_argument("octree leaf size must be in 1.." + std::to_string(kMaxLeafCells) +
                                " cells, found " + std::to_string(leaf_cells));
  return with_degree(degree, [&](auto d) { return build_for<d.value>(grid, leaf_cells); });
}

} // namespace waveiso
