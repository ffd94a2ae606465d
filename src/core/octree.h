// Builds and owns the min/max octree of accel/octree.h for one volume and degree.
#pragma once

#include <cstddef>
#include <vector>

#include "waveiso/accel/octree.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

class Octree {
 public:
  // The default leaf size b, from render_bench's sweep (BENCHMARKS.md, Table 3): with the CPU's
  // leaf lists, b = 2 renders the Table 3 frames in 0.78–0.98 of b = 4's time, for 1.1 bytes
  // per voxel instead of 0.14.
  static constexpr int kDefaultLeafCells = 2;

  // leaf_cells: b, the cells per leaf and axis (a power of two is not required).
  static Octree build(const CoefficientGrid& grid, int degree, int leaf_cells);

  // Throws std::invalid_argument unless this is the layout of an octree over a volume of n
  // samples per axis (a tree built for another volume would leave its cells unwalked, or walk
  // cells it does not have).
  void check_fits(const int (&n)[3]) const;

  OctreeView view() const;
  std::size_t memory_bytes() const { return nodes_.size() * sizeof(MinMax); }
  int degree() const { return degree_; }

 private:
  template <int D>
  static Octree build_for(const CoefficientGrid& grid, int leaf_cells);
  std::vector<MinMax> nodes_;
  OctreeView layout_; // all but the nodes pointer
  int degree_ = 0;
};

} // namespace waveiso
