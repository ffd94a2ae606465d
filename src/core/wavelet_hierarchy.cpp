#include "wavelet_hierarchy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace waveiso {

namespace {

int log2_floor(int x) {
  int l = 0;
  while ((2 << l) <= x) ++l;
  return l;
}

// Min/max of the level-0 samples over blocks of 2^l nodes per axis: the full-resolution part
// of the activation ranges.
struct BlockRanges {
  int n[3];
  std::vector<MinMax> r;
  MinMax& at(int i, int j, int k) {
    return r[static_cast<std::size_t>((std::int64_t(k) * n[1] + j) * n[0] + i)];
  }

  static BlockRanges of_samples(const NodeGrid& level0, const int (&size)[3]) {
    BlockRanges b{{size[0], size[1], size[2]}, {}};
    b.r.resize(static_cast<std::size_t>(size[0]) * size[1] * size[2]);
    for (int k = 0; k < size[2]; ++k)
      for (int j = 0; j < size[1]; ++j)
        for (int i = 0; i < size[0]; ++i) {
          const float v = float(level0.at(i, j, k));
          b.at(i, j, k) = {v, v};
        }
    return b;
  }

  BlockRanges coarser() {
    BlockRanges c{{(n[0] + 1) / 2, (n[1] + 1) / 2, (n[2] + 1) / 2}, {}};
    c.r.assign(static_cast<std::size_t>(c.n[0]) * c.n[1] * c.n[2], MinMax{INFINITY, -INFINITY});
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          MinMax& o = c.at(i / 2, j / 2, k / 2);
          const MinMax& s = at(i, j, k);
          o = {std::min(o.lo, s.lo), std::max(o.hi, s.hi)};
        }
    return c;
  }
};

} // namespace

int WaveletHierarchy::max_levels(const int (&n)[3]) {
  const int longest = std::max({n[0], n[1], n[2]});
  if (longest < 3) return 0;
  return std::min(log2_floor(longest - 1), kMaxWaveletLevels);
}

int WaveletHierarchy::default_levels(const int (&n)[3], int chunk) {
  const int longest = std::max({n[0], n[1], n[2]});
  const double ratio = double(longest - 1) / chunk;
  const int levels = ratio > 1.0 ? int(std::lround(std::log2(ratio))) : 0;
  return std::clamp(levels, 0, max_levels(n));
}

WaveletHierarchy WaveletHierarchy::build(const Volume& volume, int degree, int levels, int chunk) {
  if (degree < 1 || degree > 3)
    throw std::invalid_argument("degree must be 1, 2 or 3, found " + std::to_string(degree));
  if (!chunk_size_ok(chunk))
    throw std::invalid_argument("chunk size must be even and in " + std::to_string(kMinChunk) + ".." +
                                std::to_string(kMaxChunk) + ", found " + std::to_string(chunk));
  const int n[3] = {volume.size(0), volume.size(1), volume.size(2)};
  const int most = max_levels(n);
  if (levels < 0 || levels > most)
    throw std::invalid_argument("levels must be in 0.." + std::to_string(most) + " for a " +
                                std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" +
                                std::to_string(n[2]) + " volume, found " + std::to_string(levels));
  const auto t0 = std::chrono::steady_clock::now();
  WaveletHierarchy h;
  h.degree_ = degree;
  h.levels_ = levels;
  h.chunk_ = chunk;
  h.layout_.resize(static_cast<std::size_t>(levels) + 1);
  for (int l = 0; l <= levels; ++l) {
    LevelLayout& lay = h.layout_[static_cast<std::size_t>(l)];
    for (int a = 0; a < 3; ++a) {
      lay.hi[a] = l == 0 ? n[a] - 1 + kWaveletMargin : coarse_hi(h.layout_[l - 1].hi[a]);
      lay.chunks[a] = h.chunk_of(lay.hi[a]) + 1;
      const int cells0 = cell_count(degree, n[a]);
      lay.cells[a] = (cells0 + (1 << l) - 1) >> l;
    }
  }
  h.details_.resize(static_cast<std::size_t>(levels) + 1);
  h.ranges_.resize(static_cast<std::size_t>(levels) + 1);

  NodeGrid level = level0_nodes(volume);
  BlockRanges blocks = BlockRanges::of_samples(level, n);
  const std::int64_t chunk_nodes = std::int64_t(chunk) * chunk * chunk;
  for (int l = 1; l <= levels; ++l) {
    Subbands bands = analyze(level, degree);
    blocks = blocks.coarser();
    const LevelLayout& lay = h.layout(l);
    std::vector<float>& det = h.details_[static_cast<std::size_t>(l)];
    det.assign(static_cast<std::size_t>(lay.chunk_count() * chunk_nodes * kDetailBands), 0.0f);
    const NodeGrid& coarse = bands[0];
    for (int k = -kWaveletMargin; k <= lay.hi[2]; ++k)
      for (int j = -kWaveletMargin; j <= lay.hi[1]; ++j)
        for (int i = -kWaveletMargin; i <= lay.hi[0]; ++i) {
          const int c[3] = {h.chunk_of(i), h.chunk_of(j), h.chunk_of(k)};
          const int local[3] = {i - (c[0] - 1) * chunk, j - (c[1] - 1) * chunk, k - (c[2] - 1) * chunk};
          float* out = det.data() + (lay.chunk_index(c[0], c[1], c[2]) * chunk_nodes +
                                     (std::int64_t(local[2]) * chunk + local[1]) * chunk + local[0]) *
                                        kDetailBands;
          for (int b = 1; b < 8; ++b) out[b - 1] = float(bands[static_cast<std::size_t>(b)].at(i, j, k));
        }
    // Activation ranges: the level's coefficients and the level-0 samples near the chunk (two
    // nodes around it, which covers the support of its cells).
    std::vector<MinMax>& ranges = h.ranges_[static_cast<std::size_t>(l)];
    ranges.assign(static_cast<std::size_t>(lay.chunk_count()), MinMax{INFINITY, -INFINITY});
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx) {
          const int c[3] = {cx, cy, cz};
          int lo[3], hi[3], blo[3], bhi[3];
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::max((c[a] - 1) * chunk - 2, -kWaveletMargin);
            hi[a] = std::min(c[a] * chunk + 1, lay.hi[a]);
            blo[a] = std::max(lo[a], 0);
            bhi[a] = std::min(hi[a], blocks.n[a] - 1);
          }
          MinMax r{INFINITY, -INFINITY};
          for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
              for (int i = lo[0]; i <= hi[0]; ++i) {
                const float v = float(coarse.at(i, j, k));
                r = {std::min(r.lo, v), std::max(r.hi, v)};
              }
          for (int k = blo[2]; k <= bhi[2]; ++k)
            for (int j = blo[1]; j <= bhi[1]; ++j)
              for (int i = blo[0]; i <= bhi[0]; ++i) {
                const MinMax& s = blocks.at(i, j, k);
                r = {std::min(r.lo, s.lo), std::max(r.hi, s.hi)};
              }
          ranges[static_cast<std::size_t>(lay.chunk_index(cx, cy, cz))] = r;
        }
    level = std::move(bands[0]);
  }
  h.coarsest_.resize(level.v.size());
  std::transform(level.v.begin(), level.v.end(), h.coarsest_.begin(),
                 [](double v) { return float(v); });
  h.build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

std::size_t WaveletHierarchy::memory_bytes() const {
  std::size_t bytes = coarsest_.size() * sizeof(float);
  for (const auto& d : details_) bytes += d.size() * sizeof(float);
  for (const auto& r : ranges_) bytes += r.size() * sizeof(MinMax);
  return bytes;
}

} // namespace waveiso
