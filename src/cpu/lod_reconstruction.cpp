#include "lod_reconstruction.h"

#include "../core/bernstein_range.h"
#include "../core/dispatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace waveiso {

namespace {

using wavelet::half_floor;
using wavelet::kTapLo;

using wavelet::half_ceil;

wavelet::SynthesisTaps<float> taps_for(int degree) {
  return with_degree(degree, [](auto d) { return wavelet::synthesis_taps<d.value, float>(); });
}

} // namespace

LodReconstruction::LodReconstruction(const WaveletHierarchy& hierarchy, const Volume& volume,
                                     int leaf_cells)
    : h_(&hierarchy), volume_(&volume), degree_(hierarchy.degree()), levels_(hierarchy.levels()),
      k_(hierarchy.chunk()), b_(leaf_cells), taps_(taps_for(hierarchy.degree())) {
  static_assert(kMaxWaveletLevels + 1 <= kMaxLodLevels);
  if (leaf_cells < 1 || leaf_cells > kMaxLeafCells)
    throw std::invalid_argument("octree leaf size must be in 1.." + std::to_string(kMaxLeafCells) +
                                " cells, found " + std::to_string(leaf_cells));
  const std::size_t L = static_cast<std::size_t>(levels_);
  coeff_.resize(L + 1);
  for (auto* f : {&valid_, &was_valid_, &recomputed_, &active_, &was_active_}) f->resize(L + 1);
  for (std::size_t l = 0; l <= L; ++l) {
    const LevelLayout& lay = h_->layout(int(l));
    coeff_[l].assign(static_cast<std::size_t>(lay.nodes(0)) * lay.nodes(1) * lay.nodes(2), 0.0f);
    for (auto* f : {&valid_, &was_valid_, &recomputed_, &active_, &was_active_})
      (*f)[l].assign(static_cast<std::size_t>(lay.chunk_count()), 0);
  }
  coeff_[L] = h_->coarsest();
  std::fill(valid_[L].begin(), valid_[L].end(), 1);

  // The traversal octree: deep enough for b-cell leaves over level 0, and for every level to
  // have a depth of its own (depth levels-1-l holds nodes of b level-l cells).
  const int tree_levels = std::max(octree_levels_for(h_->layout(0).cells, b_), levels_ + 1);
  const std::size_t nodes = static_cast<std::size_t>(lay_out_octree(tree_, h_->layout(0).cells, b_, tree_levels));
  nodes_.assign(nodes, MinMax{INFINITY, -INFINITY});
  own_.assign(nodes, MinMax{INFINITY, -INFINITY});
  stop_.assign(nodes, 0);
  state_.assign(nodes, 0);
  level_.assign(nodes, 0);
  cached_.assign(nodes, 0);
  // The deepest depth at which level l's nodes still have whole level-l cells or lie inside
  // one (b a power of two: the leaf depth for every level).
  for (int l = 0; l <= levels_; ++l) {
    int d = tree_levels - 1 - l;
    auto aligned = [&](int depth) {
      const int node = b_ << (tree_levels - 1 - depth), cell = 1 << l;
      return node % cell == 0 || cell % node == 0;
    };
    while (d + 1 < tree_levels && aligned(d + 1)) ++d;
    deepest_.push_back(d);
  }
}

void LodReconstruction::activate(Vec3<double> eye, float iso, float epsilon) {
  const Vec3<double> sp = volume_->spacing(), org = volume_->origin();
  const double spacing_diagonal = std::sqrt(sp.x * sp.x + sp.y * sp.y + sp.z * sp.z);
  const double eye_xyz[3] = {eye.x, eye.y, eye.z};
  for (int l = levels_; l >= 1; --l) {
    std::swap(active_[l], was_active_[l]);
    const LevelLayout& lay = h_->layout(l);
    const double size = std::ldexp(1.0, l) * spacing_diagonal; // a node's diameter
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx) {
          const int c[3] = {cx, cy, cz};
          const std::int64_t idx = lay.chunk_index(cx, cy, cz);
          bool parent = true;
          if (l < levels_) {
            const LevelLayout& up = h_->layout(l + 1);
            int p[3];
            for (int a = 0; a < 3; ++a) p[a] = wavelet::parent_chunk(c[a], k_, up.chunks[a]);
            parent = active_[l + 1][static_cast<std::size_t>(up.chunk_index(p[0], p[1], p[2]))] != 0;
          }
          double centre[3];
          for (int a = 0; a < 3; ++a)
            centre[a] = org[a] + sp[a] * wavelet::chunk_centre(c[a], k_, l, degree_);
          const MinMax range = h_->activation_range(l, idx);
          const bool on = wavelet::chunk_is_active(parent, range.lo, range.hi, iso, centre, eye_xyz, size,
                                                   epsilon);
          active_[l][static_cast<std::size_t>(idx)] = on ? 1 : 0;
        }
  }
}

LodReconstruction::Box LodReconstruction::gather_chunks(int fine_level, const int (&chunk)[3]) const {
  const LevelLayout& fine = h_->layout(fine_level);
  const LevelLayout& coarse = h_->layout(fine_level + 1);
  Box b;
  for (int a = 0; a < 3; ++a) {
    const int f0 = std::max((chunk[a] - 1) * k_, -kWaveletMargin);
    const int f1 = std::min(chunk[a] * k_ - 1, fine.hi[a]);
    const int m0 = std::clamp(half_ceil(f0 - taps_.hi), -kWaveletMargin, coarse.hi[a]);
    const int m1 = std::clamp(half_floor(f1 - taps_.lo), -kWaveletMargin, coarse.hi[a]);
    b.lo[a] = h_->chunk_of(m0);
    b.hi[a] = h_->chunk_of(m1);
  }
  return b;
}

bool LodReconstruction::any(const Flags& f, int level, const Box& b) const {
  const LevelLayout& lay = h_->layout(level);
  for (int z = b.lo[2]; z <= b.hi[2]; ++z)
    for (int y = b.lo[1]; y <= b.hi[1]; ++y)
      for (int x = b.lo[0]; x <= b.hi[0]; ++x)
        if (f[static_cast<std::size_t>(lay.chunk_index(x, y, z))]) return true;
  return false;
}

void LodReconstruction::mark(Flags& f, int level, Box b) {
  const LevelLayout& lay = h_->layout(level);
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max(b.lo[a], 0);
    b.hi[a] = std::min(b.hi[a], lay.chunks[a] - 1);
  }
  for (int z = b.lo[2]; z <= b.hi[2]; ++z)
    for (int y = b.lo[1]; y <= b.hi[1]; ++y)
      for (int x = b.lo[0]; x <= b.hi[0]; ++x) f[static_cast<std::size_t>(lay.chunk_index(x, y, z))] = 1;
}

void LodReconstruction::mark_needed() {
  for (int l = 0; l < levels_; ++l) {
    std::swap(valid_[l], was_valid_[l]);
    std::fill(valid_[l].begin(), valid_[l].end(), 0);
  }
  // Level l's nodes in the traversal octree (depth T-1-l) each cover 2b level-(l-1) cells,
  // q·2b + [0, 2b), whose coefficients are the nodes q·2b - half + [0, 2b + degree). Every such
  // support that an active chunk's details reach is needed whole: update_tree renders a node at
  // level l exactly when its level-(l-1) support is not all reconstructed, and that must mean
  // that no active detail of level l changes it.
  const int half = degree_ / 2, span = 2 * b_;
  for (int l = 1; l <= levels_; ++l) {
    const LevelLayout& lay = h_->layout(l);
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx) {
          if (!active_[l][static_cast<std::size_t>(lay.chunk_index(cx, cy, cz))]) continue;
          const int c[3] = {cx, cy, cz};
          Box b;
          for (int a = 0; a < 3; ++a) {
            // the level-(l-1) nodes [r0, r1] that this chunk's details reach, and the
            // supports q0..q1 that overlap them
            const int r0 = 2 * (c[a] - 1) * k_ + taps_.lo, r1 = 2 * (c[a] * k_ - 1) + taps_.hi;
            const int q0 = wavelet::floor_div(r0 + half - degree_, span), q1 = wavelet::floor_div(r1 + half, span);
            b.lo[a] = h_->chunk_of(std::max(q0 * span - half, -kWaveletMargin));
            b.hi[a] = h_->chunk_of(q1 * span + span - 1 - half + degree_);
          }
          mark(valid_[l - 1], l - 1, b);
        }
  }
  // What the gathers of reconstructed chunks read, upwards.
  for (int l = 0; l + 1 < levels_; ++l) {
    const LevelLayout& lay = h_->layout(l);
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx)
          if (valid_[l][static_cast<std::size_t>(lay.chunk_index(cx, cy, cz))]) {
            const int c[3] = {cx, cy, cz};
            mark(valid_[l + 1], l + 1, gather_chunks(l, c));
          }
  }
}

wavelet::GatherJob LodReconstruction::gather_job(int l) const {
  const LevelLayout& fine = h_->layout(l);
  const LevelLayout& coarse = h_->layout(l + 1);
  wavelet::GatherJob job{};
  job.src.coeff = coeff_[static_cast<std::size_t>(l + 1)].data();
  job.src.details = h_->details(l + 1, 0);
  job.src.active = active_[static_cast<std::size_t>(l + 1)].data();
  for (int a = 0; a < 3; ++a) {
    job.src.nodes[a] = coarse.nodes(a);
    job.src.chunks[a] = coarse.chunks[a];
    job.fine_hi[a] = fine.hi[a];
    job.fine_nodes[a] = fine.nodes(a);
  }
  job.src.k = k_;
  job.taps = taps_;
  job.scratch_per_chunk = wavelet::gather_scratch_floats(k_, taps_);
  return job;
}

// The steps of wavelet/gather.h, whole planes (z) and rows (y) at a time so that the inner loops
// vectorise; the CUDA kernels run the same steps one beam per thread.
void LodReconstruction::reconstruct_chunk(int l, const int (&chunk)[3]) {
  const LevelLayout& fine = h_->layout(l);
  const wavelet::GatherSource src = gather_job(l).src;
  wavelet::GatherSpan sp[3];
  for (int a = 0; a < 3; ++a) sp[a] = wavelet::gather_span(chunk[a], k_, fine.hi[a], taps_);
  constexpr int kMaxCoarse = WaveletHierarchy::kMaxChunk / 2 + (wavelet::kTapHi - kTapLo) / 2 + 2;
  thread_local wavelet::SourceIndex index[3][kMaxCoarse];
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < sp[a].nm; ++i) index[a][i] = wavelet::source_index(sp[a].m0 + i, src.nodes[a], k_);
  // Scratch: S = the 8 subbands on the coarse block, Z = 4 after synthesis along z, Y = 2
  // after y; x last writes the level's coefficients.
  const int nx = sp[0].nm;
  const std::size_t plane = std::size_t(nx) * sp[1].nm, ns = plane * sp[2].nm;
  const std::size_t nz = plane * sp[2].nf, ny = std::size_t(nx) * sp[1].nf * sp[2].nf;
  thread_local std::vector<float> scratch;
  scratch.assign(8 * ns + 4 * nz + 2 * ny, 0.0f);
  float* S = scratch.data();
  float* Z = S + 8 * ns;
  float* Y = Z + 4 * nz;

  bool any_detail = false; // none: plain subdivision, only the low-pass band is non-zero
  for (int z = 0; z < sp[2].nm; ++z)
    for (int y = 0; y < sp[1].nm; ++y)
      for (int x = 0; x < nx; ++x) {
        const std::size_t o = (std::size_t(z) * sp[1].nm + y) * nx + x;
        float v[8];
        wavelet::read_source(src, index[0][x], index[1][y], index[2][z], v);
        for (int band = 0; band < 8; ++band) {
          S[std::size_t(band) * ns + o] = v[band];
          any_detail = any_detail || (band > 0 && v[band] != 0.0f);
        }
      }
  int first, last;
  float wh, wg;
  // z: Z[b](jz, my, mx) = Σ_mz wh·S[b] + wg·S[b|4], b = x|y bits
  for (int b = 0; b < (any_detail ? 4 : 1); ++b) // Z[1..3] stay 0 without details
    for (int jz = 0; jz < sp[2].nf; ++jz) {
      float* out = Z + std::size_t(b) * nz + std::size_t(jz) * plane;
      wavelet::tap_window(taps_, sp[2], jz, first, last);
      for (int i = first; i <= last; ++i) {
        wavelet::tap_weights(taps_, sp[2], jz, i, wh, wg);
        const float* lo = S + std::size_t(b) * ns + std::size_t(i) * plane;
        const float* hi = S + std::size_t(b | 4) * ns + std::size_t(i) * plane;
        for (std::size_t p = 0; p < plane; ++p) out[p] += wh * lo[p] + wg * hi[p];
      }
    }
  // y: Y[b](jz, jy, mx) = Σ_my wh·Z[b] + wg·Z[b|2], b = x bit
  for (int b = 0; b < (any_detail ? 2 : 1); ++b) // and so does Y[1]
    for (int jz = 0; jz < sp[2].nf; ++jz)
      for (int jy = 0; jy < sp[1].nf; ++jy) {
        float* out = Y + std::size_t(b) * ny + (std::size_t(jz) * sp[1].nf + jy) * nx;
        wavelet::tap_window(taps_, sp[1], jy, first, last);
        for (int i = first; i <= last; ++i) {
          wavelet::tap_weights(taps_, sp[1], jy, i, wh, wg);
          const float* lo = Z + std::size_t(b) * nz + std::size_t(jz) * plane + std::size_t(i) * nx;
          const float* hi = Z + std::size_t(b | 2) * nz + std::size_t(jz) * plane + std::size_t(i) * nx;
          for (int p = 0; p < nx; ++p) out[p] += wh * lo[p] + wg * hi[p];
        }
      }
  // x: the level's coefficients
  std::vector<float>& dst = coeff_[static_cast<std::size_t>(l)];
  for (int jz = 0; jz < sp[2].nf; ++jz)
    for (int jy = 0; jy < sp[1].nf; ++jy) {
      const float* lo = Y + (std::size_t(jz) * sp[1].nf + jy) * nx;
      float* out = dst.data() + (std::size_t(sp[2].f0 + jz + kWaveletMargin) * fine.nodes(1) +
                                 std::size_t(sp[1].f0 + jy + kWaveletMargin)) * fine.nodes(0) +
                   std::size_t(sp[0].f0 + kWaveletMargin);
      for (int jx = 0; jx < sp[0].nf; ++jx) out[jx] = wavelet::synthesize_beam(taps_, sp[0], jx, lo, lo + ny, 1);
    }
}

void LodReconstruction::update_tree(float iso, ThreadPool& pool) {
  const int T = tree_.levels;
  const int half = degree_ / 2;
  auto cells_of = [&](int depth, const int (&q)[3], int lc, int (&c0)[3], int (&c1)[3]) {
    return detail::lod_node_cells(tree_, depth, q, lc, h_->layout(lc).cells, c0, c1);
  };
  // The chunks holding the coefficients of level-lc cells [c0, c1].
  auto support = [&](int lc, const int (&c0)[3], const int (&c1)[3]) {
    const LevelLayout& lay = h_->layout(lc);
    Box box;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = h_->chunk_of(std::max(c0[a] - half, -kWaveletMargin));
      box.hi[a] = h_->chunk_of(std::min(c1[a] - half + degree_, lay.hi[a]));
    }
    return box;
  };
  auto all_valid = [&](int lc, const Box& box) {
    const LevelLayout& lay = h_->layout(lc);
    for (int z = box.lo[2]; z <= box.hi[2]; ++z)
      for (int y = box.lo[1]; y <= box.hi[1]; ++y)
        for (int x = box.lo[0]; x <= box.hi[0]; ++x)
          if (!valid_[static_cast<std::size_t>(lc)][static_cast<std::size_t>(lay.chunk_index(x, y, z))]) return false;
    return true;
  };
  // Top-down, one depth at a time: a node at its level's own depth whose finer coefficients are
  // not all reconstructed is rendered at that level; such a node, and each of its descendants
  // at the same level, is split further while its range holds the isovalue and the leaf depth
  // (or the deepest depth whose nodes stay aligned with that level's cells) is not reached, so
  // that rays only step through the cells near the surface. Min/max of a level-l node: the
  // Bernstein coefficients of its cells (src/core/bernstein_range.h), subdivided to the node
  // for a part of one cell; they bound the field actually rendered there.
  // state: 0 = not reached or outside, 1 = leaf (stop), 2 = descend, level still open,
  // 3 = descend at level level_ - 1.
  std::vector<std::int64_t> pending;
  for (int depth = 0; depth < T; ++depth) {
    const int natural = T - 1 - depth;
    const int nx = tree_.level_nodes(depth, 0), ny = tree_.level_nodes(depth, 1), nz = tree_.level_nodes(depth, 2);
    pending.clear();
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t id = static_cast<std::size_t>(tree_.node_index(depth, i, j, k));
          const std::size_t parent = depth == 0 ? 0 : static_cast<std::size_t>(tree_.node_index(depth - 1, i / 2, j / 2, k / 2));
          const std::uint8_t ps = depth == 0 ? 2 : state_[parent];
          const std::uint8_t plevel = depth == 0 ? 0 : level_[parent];
          const int q[3] = {i, j, k};
          int lev = -1;
          std::uint8_t st = 0;
          int c0[3], c1[3];
          if (ps == 2) {
            if (natural > levels_) {
              st = 2;
            } else if (cells_of(depth, q, natural, c0, c1)) {
              int f0[3], f1[3];
              if (natural >= 1 && cells_of(depth, q, natural - 1, f0, f1) && all_valid(natural - 1, support(natural - 1, f0, f1)))
                st = 2;
              else
                lev = natural;
            }
          } else if (ps == 3) {
            if (cells_of(depth, q, plevel - 1, c0, c1)) lev = plevel - 1;
          }
          state_[id] = st;
          level_[id] = 0;
          stop_[id] = 0;
          if (lev < 0) {
            cached_[id] = 0; // its coefficients may change unseen: recompute when it is back
            continue;
          }
          level_[id] = std::uint8_t(lev + 1);
          pending.push_back(std::int64_t(id));
          if (!(cached_[id] == lev + 1 && !any(recomputed_[static_cast<std::size_t>(lev)], lev, support(lev, c0, c1))))
            cached_[id] = 0;
        }
    const LodSceneView grids = view();
    const int batch = 64;
    pool.parallel_for(int((pending.size() + batch - 1) / batch), [&](int t) {
      const std::size_t end = std::min(pending.size(), std::size_t(t + 1) * batch);
      for (std::size_t n = std::size_t(t) * batch; n < end; ++n) {
        const std::size_t id = static_cast<std::size_t>(pending[n]);
        const int lev = level_[id] - 1;
        if (cached_[id] == 0) {
          const std::int64_t local = std::int64_t(id) - tree_.level_offset[depth];
          const int q[3] = {int(local % nx), int((local / nx) % ny), int(local / (std::int64_t(nx) * ny))};
          int c0[3], c1[3];
          cells_of(depth, q, lev, c0, c1);
          const CoefficientGrid& g = grids.level[lev].grid;
          const int node = b_ << (T - 1 - depth), cell = 1 << lev; // in level-0 cells
          if (node >= cell) {
            own_[id] = bernstein_range(degree_, g, c0, c1);
          } else {
            double u0[3], u1[3];
            for (int a = 0; a < 3; ++a) {
              u0[a] = double(q[a] * node - c0[a] * cell) / cell;
              u1[a] = u0[a] + double(node) / cell;
            }
            own_[id] = bernstein_subcell_range(degree_, g, c0, u0, u1);
          }
          cached_[id] = std::uint8_t(lev + 1);
        }
        const bool split = depth < deepest_[static_cast<std::size_t>(lev)] && own_[id].contains(iso);
        state_[id] = split ? 3 : 1;
        if (!split) {
          stop_[id] = std::uint8_t(lev + 1);
          nodes_[id] = own_[id];
        }
      }
    });
  }
  // Bottom-up: inner nodes bound their children; the rest are empty.
  for (int depth = T - 1; depth >= 0; --depth)
    for (int k = 0; k < tree_.level_nodes(depth, 2); ++k)
      for (int j = 0; j < tree_.level_nodes(depth, 1); ++j)
        for (int i = 0; i < tree_.level_nodes(depth, 0); ++i) {
          const std::size_t id = static_cast<std::size_t>(tree_.node_index(depth, i, j, k));
          if (state_[id] == 1) continue;
          MinMax r{INFINITY, -INFINITY};
          if (state_[id] >= 2 && depth + 1 < T) {
            for (int c = 0; c < 8; ++c) {
              const int ci = 2 * i + (c & 1), cj = 2 * j + ((c >> 1) & 1), ck = 2 * k + (c >> 2);
              if (!tree_.in_grid(depth + 1, ci, cj, ck)) continue;
              const MinMax& m = nodes_[static_cast<std::size_t>(tree_.node_index(depth + 1, ci, cj, ck))];
              r = {std::min(r.lo, m.lo), std::max(r.hi, m.hi)};
            }
          }
          nodes_[id] = r;
        }
}

LodStats LodReconstruction::update(Vec3<double> eye, float iso, float epsilon, ThreadPool& pool,
                                   ChunkReconstructor* device) {
  if (!(epsilon >= 0.0f) || !std::isfinite(epsilon))
    throw std::invalid_argument("lod: expected a finite ε >= 0, got " + std::to_string(epsilon));
  if (!std::isfinite(iso)) throw std::invalid_argument("isovalue is not finite");
  if (!std::isfinite(eye.x) || !std::isfinite(eye.y) || !std::isfinite(eye.z))
    throw std::invalid_argument("eye position is not finite");
  const auto t0 = std::chrono::steady_clock::now();
  LodStats stats;
  // Another executor's copy of the levels is stale: redo everything there.
  if (device != last_device_ || (device && !device->holds(*this))) first_ = true;
  activate(eye, iso, epsilon);
  mark_needed();
  for (int l = levels_ - 1; l >= 0; --l) {
    const LevelLayout& lay = h_->layout(l);
    Flags& redo = recomputed_[static_cast<std::size_t>(l)];
    ChunkReconstructor::Work work;
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx) {
          const std::size_t idx = static_cast<std::size_t>(lay.chunk_index(cx, cy, cz));
          redo[idx] = 0;
          if (!valid_[l][idx]) continue;
          ++stats.chunks_valid;
          const int c[3] = {cx, cy, cz};
          const Box g = gather_chunks(l, c);
          bool dirty = first_ || !was_valid_[l][idx] || any(recomputed_[l + 1], l + 1, g);
          if (!dirty) { // an activation change among the details the gather reads
            const LevelLayout& up = h_->layout(l + 1);
            for (int z = g.lo[2]; z <= g.hi[2] && !dirty; ++z)
              for (int y = g.lo[1]; y <= g.hi[1] && !dirty; ++y)
                for (int x = g.lo[0]; x <= g.hi[0] && !dirty; ++x) {
                  const std::size_t u = static_cast<std::size_t>(up.chunk_index(x, y, z));
                  dirty = active_[l + 1][u] != was_active_[l + 1][u];
                }
          }
          if (dirty) {
            redo[idx] = 1;
            work.push_back({cx, cy, cz});
          }
        }
    if (device) {
      device->reconstruct(*this, l, work);
    } else {
      pool.parallel_for(int(work.size()), [&](int w) {
        const int c[3] = {work[std::size_t(w)][0], work[std::size_t(w)][1], work[std::size_t(w)][2]};
        reconstruct_chunk(l, c);
      });
    }
    stats.chunks_reconstructed += std::int64_t(work.size());
  }
  if (device) device->finish(*this, coeff_);
  last_device_ = device;
  update_tree(iso, pool);
  first_ = false;
  for (int l = 1; l <= levels_; ++l) {
    stats.chunks_total += std::int64_t(active_[l].size());
    stats.chunks_active += std::count(active_[l].begin(), active_[l].end(), std::uint8_t(1));
  }
  stats.reconstruct_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

LodSceneView LodReconstruction::view() const {
  LodSceneView v;
  v.levels = levels_ + 1;
  for (int l = 0; l <= levels_; ++l) {
    const LevelLayout& lay = h_->layout(l);
    SceneView& s = v.level[l];
    s.grid.stride_y = lay.nodes(0);
    s.grid.stride_z = s.grid.stride_y * lay.nodes(1);
    // at(i, j, k) reads node (i, j, k): the window starts kWaveletMargin nodes before node 0
    const std::int64_t shift = kWaveletMargin - kGridPad;
    s.grid.data = coeff_[static_cast<std::size_t>(l)].data() + shift * (1 + s.grid.stride_y + s.grid.stride_z);
    for (int a = 0; a < 3; ++a) {
      s.grid.n[a] = l == 0 ? volume_->size(a) : lay.hi[a] - kWaveletMargin + 1;
      s.cells[a] = lay.cells[a];
    }
    s.tree.leaf_cells = b_;
  }
  OctreeView& t = v.level[0].tree;
  t = tree_;
  t.nodes = nodes_.data();
  t.stop = stop_.data();
  return v;
}

std::size_t LodReconstruction::memory_bytes() const {
  std::size_t bytes = nodes_.size() * (2 * sizeof(MinMax) + 4);
  for (const auto& c : coeff_) bytes += c.size() * sizeof(float);
  for (const auto* f : {&valid_, &was_valid_, &recomputed_, &active_, &was_active_})
    for (const auto& v : *f) bytes += v.size();
  return bytes;
}

} // namespace waveiso
