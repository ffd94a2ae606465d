// A voxel volume ready to render: the coefficient grid (padded float32, scene/grid.h) with its
// world placement (DESIGN §1: sample (i, j, k) sits at origin + (i·sx, j·sy, k·sz)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "waveiso/math/vec3.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

// The most samples along one axis: cell coordinates are float32, whose integers are exact below 2^24.
inline constexpr int kMaxVolumeSide = 1 << 24;

class Volume {
 public:
  // samples: nx·ny·nz values in (nz, ny, nx) C order, x fastest. Throws std::invalid_argument
  // for an axis with fewer than 2 or more than kMaxVolumeSide samples, more than 2^34 samples, a
  // non-positive or non-finite spacing, a non-finite origin or extent, a spacing or an extent
  // beyond float32's range, a NaN/Inf sample (naming its index), samples beyond 2^96 in
  // magnitude, or float64 samples that all round to one float32 value.
  template <class Sample>
  static Volume from_samples(const Sample* samples, int nx, int ny, int nz, Vec3<double> spacing,
                             Vec3<double> origin);

  CoefficientGrid grid() const;
  int size(int axis) const { return n_[axis]; }
  Vec3<double> spacing() const { return spacing_; }
  Vec3<double> origin() const { return origin_; }
  float min_value() const { return min_; }
  float max_value() const { return max_; }
  std::size_t memory_bytes() const { return padded_.size() * sizeof(float); }

 private:
  Volume() = default;
  std::vector<float> padded_;
  int n_[3] = {0, 0, 0};
  Vec3<double> spacing_{1, 1, 1}, origin_{0, 0, 0};
  float min_ = 0, max_ = 0;
};

} // namespace waveiso
