// Separable 3-D wavelet analysis and synthesis of one level (paper §3.5, DESIGN §6), in double.
//
// A level is a NodeGrid: B-spline coefficients over the node window [-kMargin, hi] per axis,
// clamped beyond it (wavelet/lifting.h explains why the window grows by kMargin per level and
// why the clamp is then exact). One analysis step applies the 1-D lifting of wavelet/lifting.h
// along x, then y, then z, and yields 8 subbands on the coarse window: band 0 is the coarse
// level, bands 1..7 the details (bit 1: high-pass along x, 2: along y, 4: along z).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "volume.h"
#include "waveiso/wavelet/lifting.h"

namespace waveiso {

inline constexpr int kWaveletMargin = wavelet::kMargin; // nodes stored beyond the previous level's image

struct NodeGrid {
  int hi[3] = {0, 0, 0};  // last stored node per axis; the first is -kWaveletMargin
  std::vector<double> v;  // x fastest

  static NodeGrid zeros(const int (&hi)[3]);
  int size(int axis) const { return hi[axis] + kWaveletMargin + 1; }
  std::int64_t index(int i, int j, int k) const {
    return ((std::int64_t(k) + kWaveletMargin) * size(1) + (j + kWaveletMargin)) * size(0) +
           (i + kWaveletMargin);
  }
  double at(int i, int j, int k) const { return v[static_cast<std::size_t>(index(i, j, k))]; }
  double& at(int i, int j, int k) { return v[static_cast<std::size_t>(index(i, j, k))]; }
};

// The coarse window of a fine one: wide enough that beyond it the coarse level is constant and
// the details vanish (every analysis tap reaches at most 3 fine nodes from 2m).
constexpr int coarse_hi(int fine_hi) { return (fine_hi + kWaveletMargin + 1) / 2; }

// The volume's samples as level 0: nodes 0..n-1 plus clamped copies in the margins.
NodeGrid level0_nodes(const Volume& volume);

using Subbands = std::array<NodeGrid, 8>;

// One analysis step of the clamped signal `fine` for B-spline degree 1, 2 or 3.
Subbands analyze(const NodeGrid& fine, int degree);

// Its inverse: the fine window [-kMargin, fine_hi] from the 8 subbands (coarse clamped, details
// zero beyond their window).
NodeGrid synthesize(const Subbands& bands, int degree, const int (&fine_hi)[3]);

} // namespace waveiso
