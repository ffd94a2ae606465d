// The wavelet hierarchy (DESIGN §6) and view-dependent reconstruction (src/cpu/lod_reconstruction.h).
//
// References: the subdivision masks and analysis filters of DESIGN §6 (exact dyadic values),
// perfect reconstruction in double, a direct B-spline evaluator written here from the basis
// functions, a double-precision synthesis with the inactive details zeroed (the mixed field as
// one spline), and the plain single-resolution renderer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "../../src/core/wavelet_hierarchy.h"
#include "../../src/cpu/lod_reconstruction.h"
#include "../../src/cpu/render.h"
#include "waveiso/wavelet/lifting.h"

namespace waveiso {
namespace {

using wavelet::half_floor;

// Uniform B-spline basis of degree D on a cell, u in [0, 1].
void basis(int D, double u, double (&w)[4]) {
  const double v = 1 - u;
  switch (D) {
    case 1: w[0] = v; w[1] = u; break;
    case 2: w[0] = v * v / 2; w[1] = (-2 * u * u + 2 * u + 1) / 2; w[2] = u * u / 2; break;
    default:
      w[0] = v * v * v / 6;
      w[1] = (3 * u * u * u - 6 * u * u + 4) / 6;
      w[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6;
      w[3] = u * u * u / 6;
  }
}

// The spline of node values `at(i, j, k)` (clamped outside [lo, hi]) at cell-space point y.
template <class At>
double spline_at(int D, const At& at, const double (&y)[3]) {
  int c[3];
  double w[3][4];
  for (int a = 0; a < 3; ++a) {
    c[a] = int(std::floor(y[a]));
    basis(D, y[a] - c[a], w[a]);
  }
  double f = 0;
  for (int k = 0; k <= D; ++k)
    for (int j = 0; j <= D; ++j)
      for (int i = 0; i <= D; ++i)
        f += w[0][i] * w[1][j] * w[2][k] * at(c[0] - D / 2 + i, c[1] - D / 2 + j, c[2] - D / 2 + k);
  return f;
}

double node_grid_value(const NodeGrid& g, int i, int j, int k) {
  return g.at(std::clamp(i, -kWaveletMargin, g.hi[0]), std::clamp(j, -kWaveletMargin, g.hi[1]),
              std::clamp(k, -kWaveletMargin, g.hi[2]));
}

Volume random_volume(int nx, int ny, int nz, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(std::size_t(nx) * ny * nz);
  for (double& x : v) x = u(rng);
  return Volume::from_samples(v.data(), nx, ny, nz, {1, 1, 1}, {0, 0, 0});
}

// Distance to a centre: a sphere whose coarse approximations are not the same function.
Volume ball_volume(int n, Vec3<double> c, Vec3<double> spacing = {1, 1, 1}, Vec3<double> origin = {0, 0, 0}) {
  std::vector<float> v(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        v[(std::size_t(k) * n + j) * n + i] =
            float(std::sqrt((i - c.x) * (i - c.x) + (j - c.y) * (j - c.y) + (k - c.z) * (k - c.z)));
  return Volume::from_samples(v.data(), n, n, n, spacing, origin);
}

TEST(WaveletFilters, ZeroDetailSynthesisIsTheSubdivisionMask) {
  // x(j) = Σ h[j - 2m] s(m): DESIGN §6's masks, with the dual (even D) coarse node m at 2m + 1/2.
  const double h1[] = {0.5, 1.0, 0.5};               // t = -1..1
  const double h2[] = {0.25, 0.75, 0.75, 0.25};      // t = -1..2
  const double h3[] = {0.125, 0.5, 0.75, 0.5, 0.125}; // t = -2..2
  auto check = [](const auto& f, const double* h, int lo, int n) {
    for (int t = wavelet::kTapLo; t <= wavelet::kTapHi; ++t) {
      const double want = (t >= lo && t < lo + n) ? h[t - lo] : 0.0;
      EXPECT_EQ(f.h[t - wavelet::kTapLo], want) << "t=" << t;
    }
  };
  check(wavelet::synthesis_taps<1, double>(), h1, -1, 3);
  check(wavelet::synthesis_taps<2, double>(), h2, -1, 4);
  check(wavelet::synthesis_taps<3, double>(), h3, -2, 5);
}

template <int D>
void check_analysis_lowpass(const std::vector<double>& want, int first) {
  // the response of s(0) to a unit sample at fine node j
  for (int j = -8; j <= 8; ++j) {
    struct Delta {
      int at;
      double operator()(int i) const { return i == at ? 1.0 : 0.0; }
    };
    double s, d;
    wavelet::analyze_node<D, double>(Delta{j}, 0, s, d);
    const int t = j - first;
    EXPECT_DOUBLE_EQ(s, (t >= 0 && t < int(want.size())) ? want[std::size_t(t)] : 0.0) << "D=" << D << " j=" << j;
  }
}

TEST(WaveletFilters, AnalysisLowPassIsCdf) {
  check_analysis_lowpass<1>({-1 / 8., 2 / 8., 6 / 8., 2 / 8., -1 / 8.}, -2);          // CDF(2,2)
  check_analysis_lowpass<2>({-1 / 4., 3 / 4., 3 / 4., -1 / 4.}, -1);                  // CDF(3,1)
  check_analysis_lowpass<3>({3 / 32., -12 / 32., 5 / 32., 40 / 32., 5 / 32., -12 / 32., 3 / 32.}, -3); // CDF(4,2)
}

// The details of a polynomial sequence of degree <= D vanish (a degree-D B-spline whose
// coefficients are such a sequence is a polynomial, which the coarse level holds exactly), and
// those of degree D + 1 do not: the analysis high-pass has exactly D + 1 vanishing moments.
template <int D>
void check_vanishing_moments() {
  for (int k = 0; k <= D + 1; ++k) {
    double worst = 0;
    for (int m = -3; m <= 5; ++m) {
      double s, d;
      wavelet::analyze_node<D, double>([k](int i) { return std::pow(double(i) - 0.3, k); }, m, s, d);
      worst = std::max(worst, std::abs(d));
    }
    if (k <= D) {
      EXPECT_LT(worst, 1e-12) << "D=" << D << " degree " << k;
    } else {
      EXPECT_GT(worst, 0.5) << "D=" << D << " degree " << k;
    }
  }
}

TEST(WaveletFilters, AnalysisHighPassHasDPlusOneVanishingMoments) {
  check_vanishing_moments<1>();
  check_vanishing_moments<2>();
  check_vanishing_moments<3>();
}

TEST(WaveletFilters, TapWindowHoldsTheWholeSupport) {
  for (int D = 1; D <= 3; ++D) {
    const auto f = D == 1 ? wavelet::synthesis_taps<1, double>()
                 : D == 2 ? wavelet::synthesis_taps<2, double>() : wavelet::synthesis_taps<3, double>();
    EXPECT_GT(f.lo, wavelet::kTapLo) << D;
    EXPECT_LT(f.hi, wavelet::kTapHi) << D;
  }
}

class WaveletDegree : public ::testing::TestWithParam<int> {};

TEST_P(WaveletDegree, AnalysisThenSynthesisIsTheIdentityForOddSizes) {
  const int D = GetParam();
  const Volume v = random_volume(13, 9, 7, 7u + unsigned(D));
  NodeGrid fine = level0_nodes(v);
  // two levels down and back up
  Subbands b1 = analyze(fine, D);
  Subbands b2 = analyze(b1[0], D);
  const int h1[3] = {b1[0].hi[0], b1[0].hi[1], b1[0].hi[2]};
  b1[0] = synthesize(b2, D, h1);
  const NodeGrid back = synthesize(b1, D, fine.hi);
  double worst = 0;
  for (std::size_t i = 0; i < fine.v.size(); ++i) worst = std::max(worst, std::abs(back.v[i] - fine.v[i]));
  EXPECT_LT(worst, 1e-12);
}

TEST_P(WaveletDegree, CoarseLevelIsConstantBeyondItsWindow) {
  // The clamp of each stored level is exact: beyond the volume along an axis, every subband is
  // constant along that axis, and the ones high-pass along it vanish (what lets every level use
  // the clamp convention of DESIGN §1).
  const int D = GetParam();
  const Volume v = random_volume(11, 10, 9, 3u);
  const Subbands b = analyze(level0_nodes(v), D);
  for (int a = 0; a < 3; ++a)
    for (int band = 0; band < 8; ++band)
      for (int i = -kWaveletMargin; i <= -3; ++i)
        for (int other = 0; other <= 3; ++other) {
          int p[3] = {other, 2, other}, q[3] = {other, 2, other};
          p[a] = i;
          q[a] = -kWaveletMargin;
          const double want = (band & (1 << a)) ? 0.0 : b[std::size_t(band)].at(q[0], q[1], q[2]);
          EXPECT_NEAR(b[std::size_t(band)].at(p[0], p[1], p[2]), want, 1e-13) << a << " " << band;
        }
}

// A level's window [-kMargin, hi] with the clamp beyond it holds every level below it exactly:
// each level analysed from the clamped window equals, inside the window and (clamped, details
// zero) beyond it on both sides, the analysis of the same line on a window far wider than any
// filter reaches. In 1-D, for sizes down to one sample and up to 7 levels.
template <int D>
double windowed_analysis_error(int n, int levels) {
  constexpr int kWide = 4096, M = kWaveletMargin;
  std::vector<double> samples(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) samples[std::size_t(i)] = std::sin(1.7 * i) + 0.3 * i;
  auto clamped = [&](int i) { return samples[std::size_t(std::clamp(i, 0, n - 1))]; };
  int hi = n - 1 + M, wide_lo = -kWide, wide_hi = n - 1 + kWide;
  std::vector<double> fine, wide;
  for (int i = -M; i <= hi; ++i) fine.push_back(clamped(i));
  for (int i = wide_lo; i <= wide_hi; ++i) wide.push_back(clamped(i));
  double worst = 0;
  for (int l = 1; l <= levels; ++l) {
    const int next_hi = coarse_hi(hi); // the next level's window, as the hierarchy stores it
    const wavelet::ClampedLine<double> line{fine.data(), -M, int(fine.size())};
    std::vector<double> s, d;
    for (int m = -M; m <= next_hi; ++m) {
      double a, b;
      wavelet::analyze_node<D, double>(line, m, a, b);
      s.push_back(a);
      d.push_back(b);
    }
    const int wide_coarse_lo = wavelet::half_floor(wide_lo) + M, wide_coarse_hi = wavelet::half_floor(wide_hi) - M;
    const wavelet::ClampedLine<double> wide_line{wide.data(), wide_lo, int(wide.size())};
    std::vector<double> wide_s;
    for (int m = wide_coarse_lo; m <= wide_coarse_hi; ++m) {
      double a, b;
      wavelet::analyze_node<D, double>(wide_line, m, a, b);
      const bool inside = m >= -M && m <= next_hi;
      const double got_s = s[std::size_t(std::clamp(m, -M, next_hi) + M)], got_d = inside ? d[std::size_t(m + M)] : 0.0;
      worst = std::max({worst, std::abs(got_s - a), std::abs(got_d - b)});
      wide_s.push_back(a);
    }
    fine = s;
    hi = next_hi;
    wide = wide_s;
    wide_lo = wide_coarse_lo;
    wide_hi = wide_coarse_hi;
  }
  return worst;
}

TEST(WaveletFilters, WindowedAnalysisIsTheUnboundedOne) {
  for (int n : {1, 2, 3, 4, 5, 8, 9, 17, 100, 257})
    for (int levels : {1, 3, 7}) {
      EXPECT_LT(windowed_analysis_error<1>(n, levels), 1e-9) << "D=1 n=" << n << " levels " << levels;
      EXPECT_LT(windowed_analysis_error<2>(n, levels), 1e-9) << "D=2 n=" << n << " levels " << levels;
      EXPECT_LT(windowed_analysis_error<3>(n, levels), 1e-9) << "D=3 n=" << n << " levels " << levels;
    }
}

TEST_P(WaveletDegree, ZeroDetailsGiveTheSameSpline) {
  // Synthesis with zero details is B-spline subdivision: the fine spline at y equals the coarse
  // spline at y / 2 (cell spaces nest), everywhere in the box.
  const int D = GetParam();
  const Volume v = random_volume(10, 12, 9, 11u);
  Subbands b = analyze(level0_nodes(v), D);
  for (int band = 1; band < 8; ++band) std::fill(b[std::size_t(band)].v.begin(), b[std::size_t(band)].v.end(), 0.0);
  const NodeGrid fine = synthesize(b, D, level0_nodes(v).hi);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0.0, 9.0), uy(0.0, 11.0), uz(0.0, 8.0);
  const double shift = (D % 2 == 0) ? 0.5 : 0.0;
  for (int t = 0; t < 200; ++t) {
    const double x[3] = {ux(rng), uy(rng), uz(rng)};
    const double y0[3] = {x[0] + shift, x[1] + shift, x[2] + shift};
    const double y1[3] = {y0[0] / 2, y0[1] / 2, y0[2] / 2};
    const double f = spline_at(D, [&](int i, int j, int k) { return node_grid_value(fine, i, j, k); }, y0);
    const double c = spline_at(D, [&](int i, int j, int k) { return node_grid_value(b[0], i, j, k); }, y1);
    EXPECT_NEAR(f, c, 1e-12) << "D=" << D;
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, WaveletDegree, ::testing::Values(1, 2, 3));

// ---- hierarchy and view-dependent reconstruction ----------------------------------------------

TEST(WaveletHierarchy, LevelsAndErrors) {
  const int n128[3] = {128, 128, 128}, n40[3] = {40, 33, 17}, n2[3] = {2, 2, 2};
  EXPECT_EQ(WaveletHierarchy::default_levels(n128, 8), 4);
  EXPECT_EQ(WaveletHierarchy::max_levels(n128), 6);
  EXPECT_EQ(WaveletHierarchy::max_levels(n2), 0);
  EXPECT_LE(WaveletHierarchy::default_levels(n40, 8), WaveletHierarchy::max_levels(n40));
  const Volume v = random_volume(9, 9, 9, 1u);
  EXPECT_THROW(WaveletHierarchy::build(v, 3, 4, 8), std::invalid_argument); // 2^4 > 8
  EXPECT_THROW(WaveletHierarchy::build(v, 4, 1, 8), std::invalid_argument);
  EXPECT_THROW(WaveletHierarchy::build(v, 3, 1, 7), std::invalid_argument);
  EXPECT_THROW(WaveletHierarchy::build(v, 3, 1, 2), std::invalid_argument); // chunk 0 must hold the margin
  EXPECT_NO_THROW(WaveletHierarchy::build(v, 3, 1, 4)); // the smallest, kMinChunk
  EXPECT_NO_THROW(WaveletHierarchy::build(v, 3, 3, 8));
}

TEST(WaveletHierarchy, EpsilonErrors) {
  const Volume v = random_volume(17, 17, 17, 2u);
  const WaveletHierarchy h = WaveletHierarchy::build(v, 3, 2, 8);
  LodReconstruction lod(h, v, 4);
  ThreadPool pool(2);
  EXPECT_THROW(lod.update({40, 40, 40}, 0.0f, -0.1f, pool), std::invalid_argument);
  EXPECT_THROW(lod.update({40, 40, 40}, 0.0f, NAN, pool), std::invalid_argument);
  EXPECT_THROW(lod.update({40, 40, 40}, NAN, 0.1f, pool), std::invalid_argument);
}

// The mixed field where the LOD octree's stop node containing cell-space point y renders it,
// at the level the node names.
double mixed_field(const LodReconstruction& lod, int D, const double (&y0)[3]) {
  const LodSceneView s = lod.view();
  const OctreeView& t = s.level[0].tree;
  for (int depth = 0; depth < t.levels; ++depth) {
    const double size = double(t.leaf_cells) * std::ldexp(1.0, t.levels - 1 - depth); // node side in level-0 cells
    int q[3];
    for (int a = 0; a < 3; ++a) q[a] = int(std::floor(y0[a] / size));
    if (t.is_leaf(depth, q[0], q[1], q[2])) {
      const int l = int(t.stop[t.node_index(depth, q[0], q[1], q[2])]) - 1;
      if (l < 0) {
        ADD_FAILURE() << "a leaf inside the volume without a level";
        return 0;
      }
      const SceneView& ls = s.level[l];
      double yl[3];
      for (int a = 0; a < 3; ++a) yl[a] = std::min(y0[a] * std::ldexp(1.0, -l), ls.cells[a] - 1e-9);
      return spline_at(D, [&](int i, int j, int k) { return double(*ls.grid.at(i, j, k)); }, yl);
    }
  }
  ADD_FAILURE() << "no leaf";
  return 0;
}

// The reference: double synthesis from the coarsest level with only active chunks' details.
NodeGrid masked_synthesis(const WaveletHierarchy& h, const LodReconstruction& lod) {
  const int L = h.levels(), k = h.chunk();
  NodeGrid level;
  const LevelLayout& top = h.layout(L);
  level = NodeGrid::zeros(top.hi);
  for (std::size_t i = 0; i < level.v.size(); ++i) level.v[i] = h.coarsest()[i];
  for (int l = L; l >= 1; --l) {
    const LevelLayout& lay = h.layout(l);
    Subbands b;
    b[0] = level;
    for (int band = 1; band < 8; ++band) b[std::size_t(band)] = NodeGrid::zeros(lay.hi);
    for (int z = -kWaveletMargin; z <= lay.hi[2]; ++z)
      for (int y = -kWaveletMargin; y <= lay.hi[1]; ++y)
        for (int x = -kWaveletMargin; x <= lay.hi[0]; ++x) {
          const int c[3] = {h.chunk_of(x), h.chunk_of(y), h.chunk_of(z)};
          const std::int64_t ci = lay.chunk_index(c[0], c[1], c[2]);
          if (!lod.chunk_active(l, ci)) continue;
          const float* d = h.details(l, ci) +
                           ((std::int64_t(z - (c[2] - 1) * k) * k + (y - (c[1] - 1) * k)) * k + (x - (c[0] - 1) * k)) * 7;
          for (int band = 1; band < 8; ++band) b[std::size_t(band)].at(x, y, z) = d[band - 1];
        }
    level = synthesize(b, h.degree(), h.layout(l - 1).hi);
  }
  return level;
}

class LodDegree : public ::testing::TestWithParam<int> {};

// Crack-freeness: the rendered mixed-level field is one spline — the synthesis with the
// inactive details zeroed — at random points and on both sides of every node boundary; with
// `levels_used`, the scene's nodes use level 0 and a coarser one.
void expect_mixed_field_is_the_masked_synthesis(int D, int chunk, bool levels_used = true, int leaf = 4) {
  const int n = 48;
  const Volume v = ball_volume(n, {20.3, 24.1, 22.7});
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, chunk);
  LodReconstruction lod(h, v, leaf);
  ThreadPool pool(2);
  // ε scales with the chunk: these scenes were chosen with chunks of `chunk` nodes compared at
  // 0.6 of their distance, i.e. nodes at 0.6 / chunk
  const LodStats st = lod.update({-30, 10, 25}, 12.0f, 0.6f / float(chunk), pool);
  ASSERT_GT(st.chunks_active, 0);
  ASSERT_LT(st.chunks_active, st.chunks_total); // really mixed
  const NodeGrid ref = masked_synthesis(h, lod);
  const double shift = (D % 2 == 0) ? 0.5 : 0.0;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, n - 1.0);
  const int face = 2 * leaf < n ? leaf : 4; // leaf faces (or chunk faces, 4 dividing every k)
  std::uniform_int_distribution<int> boundary(1, (n - 1) / face);
  int levels_seen[8] = {};
  for (int t = 0; t < 3000; ++t) {
    double y[3] = {u(rng) + shift, u(rng) + shift, u(rng) + shift};
    if (t % 2 == 1) y[t % 3] = double(face) * boundary(rng) + ((t / 2) % 2 ? 1e-4 : -1e-4);
    const double want = spline_at(D, [&](int i, int j, int k) { return node_grid_value(ref, i, j, k); }, y);
    const double got = mixed_field(lod, D, y);
    // float32 reconstruction (3 levels × 3 separable passes over values up to ~40, 5e-6 an ulp
    // each) against the double reference: measured <= 1.1e-5 over every chunk and leaf size
    // below; a crack, a node rendered at a level that active details change, was 9e-3 .. 0.54.
    ASSERT_NEAR(got, want, 1e-4) << "D=" << D << " at " << y[0] << "," << y[1] << "," << y[2];
  }
  // every level is in use somewhere along the volume
  const LodSceneView s = lod.view();
  const OctreeView& t = s.level[0].tree;
  for (std::int64_t q = 0; q < t.node_count(); ++q)
    if (const int stop = t.stop[q]) ++levels_seen[stop - 1];
  if (levels_used) {
    EXPECT_GT(levels_seen[0], 0);
    EXPECT_GT(levels_seen[1] + levels_seen[2] + levels_seen[3], 0);
  }
}

TEST_P(LodDegree, MixedFieldIsTheMaskedSynthesisEverywhere) { expect_mixed_field_is_the_masked_synthesis(GetParam(), 8); }

// Other chunk sizes k (down to WaveletHierarchy::kMinChunk) and leaf sizes b: a traversal node's
// support then spans several chunks (2b + degree coefficients against k; b = 8 and k = 8 once
// rendered coarse levels where active details reached, a crack). The levels these scenes use
// are their own: some leave none at level 0.
TEST_P(LodDegree, MixedFieldIsTheMaskedSynthesisForOtherChunkAndLeafSizes) {
  const int chunk_leaf[][2] = {{WaveletHierarchy::kMinChunk, 1}, {4, 4}, {4, 8}, {6, 4}, {6, 8},
                               {8, 2}, {8, 8}, {8, 16}, {16, 3}, {8, 64}};
  for (const auto& [chunk, leaf] : chunk_leaf) {
    SCOPED_TRACE("chunk " + std::to_string(chunk) + ", leaf " + std::to_string(leaf));
    expect_mixed_field_is_the_masked_synthesis(GetParam(), chunk, false, leaf);
  }
}

TEST_P(LodDegree, FullResolutionEqualsThePlainRenderer) {
  const int D = GetParam();
  const int n = 40;
  const Volume v = ball_volume(n, {19.2, 18.7, 20.4}, {1.0, 1.1, 0.9});
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 2, 8);
  LodReconstruction lod(h, v, 4);
  CpuRenderer r(2);
  const Camera cam{{-25, 12, 60}, {19, 20, 18}, {0, 0, 1}, 45.0, 64, 48};
  const LodStats st = lod.update(cam.eye, 11.0f, 0.0f, r.pool());
  EXPECT_EQ(st.chunks_active, st.chunks_total);
  const Frame plain = r.render(v, Octree::build(v.grid(), D, 4), cam, 11.0f, RenderSettings{});
  const Frame mixed = r.render(lod, cam, 11.0f, RenderSettings{});
  int mismatched = 0;
  for (std::size_t p = 0; p < plain.depth.size(); ++p) {
    const bool a = std::isfinite(plain.depth[p]), b = std::isfinite(mixed.depth[p]);
    if (a != b) { ++mismatched; continue; }
    if (a) {
      EXPECT_NEAR(mixed.depth[p], plain.depth[p], 1e-3) << p;
      EXPECT_EQ(mixed.level[p], 0);
    }
  }
  EXPECT_LE(mismatched, 2); // silhouette pixels, from float rounding of the reconstruction
  EXPECT_GT(plain.hits, 300);
}

TEST_P(LodDegree, ClosedSurfaceHasNoHolesAtMixedLevels) {
  // A ball of radius 12: every ray whose chord through the analytic ball is long must hit the
  // mixed-level surface (a crack between levels would let it through).
  const int D = GetParam();
  const int n = 48;
  const Vec3<double> c{23.6, 24.2, 23.1};
  const Volume v = ball_volume(n, c);
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  CpuRenderer r(2);
  for (const int leaf : {4, 1}) { // 1: coarse leaves of half and a quarter of a cell
    LodReconstruction lod(h, v, leaf);
    for (const Vec3<double> eye : {Vec3<double>{-40, 20, 30}, Vec3<double>{24, 90, 24}, Vec3<double>{30, 30, -45}}) {
      const Camera cam{eye, c, {0, 0, 1}, 30.0, 96, 96};
      const LodStats st = lod.update(eye, 12.0f, 0.075f, r.pool());
      EXPECT_LT(st.chunks_active, st.chunks_total);
      RenderSettings exact, sampling;
      sampling.method = Method::kSampling;
      sampling.sampling_step = 0.25f;
      for (const RenderSettings& rs : {exact, sampling}) {
        const Frame f = r.render(lod, cam, 12.0f, rs);
        const CameraFrame cf = make_camera_frame(cam);
        int holes = 0, deep = 0, levels_hit[8] = {};
        for (int row = 0; row < cam.height; ++row)
          for (int col = 0; col < cam.width; ++col) {
            const Vec3<double> d = cf.direction(row, col);
            const Vec3<double> o = eye - c;
            const double b = dot(o, d), disc = b * b - (dot(o, o) - 144.0);
            const std::size_t px = std::size_t(row) * cam.width + col;
            if (disc > 36.0) { // chord longer than 12 voxels
              ++deep;
              if (!std::isfinite(f.depth[px])) ++holes;
            }
            if (f.level[px] != kNoLevel) ++levels_hit[f.level[px]];
          }
        EXPECT_EQ(holes, 0) << "D=" << D << " b=" << leaf;
        EXPECT_GT(deep, 1000);
        EXPECT_GT(levels_hit[1] + levels_hit[2] + levels_hit[3], 0) << "some pixels at coarser levels";
      }
    }
  }
}

TEST_P(LodDegree, NodeRangesBoundTheRenderedField) {
  // Skipping is only safe if every leaf's range holds the field rendered in it: the spline of
  // the leaf's level, sampled on a 7³ grid over the leaf's box (faces included), lies within
  // [lo, hi] up to float rounding, for leaves of whole cells and for parts of one coarse cell
  // (subdivided Bernstein ranges), at leaf sizes 4, 2 and 1.
  const int D = GetParam();
  const int n = 48;
  const Volume v = ball_volume(n, {20.3, 24.1, 22.7});
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  ThreadPool pool(2);
  for (const int b : {4, 2, 1}) {
    LodReconstruction lod(h, v, b);
    lod.update({-30, 10, 25}, 12.0f, 0.075f, pool);
    const LodSceneView s = lod.view();
    const OctreeView& t = s.level[0].tree;
    int coarse_split = 0, part_of_cell = 0;
    double worst = 0;
    for (int depth = 0; depth < t.levels; ++depth) {
      const int node = b << (t.levels - 1 - depth); // node side in level-0 cells
      for (int k = 0; k < t.level_nodes(depth, 2); ++k)
        for (int j = 0; j < t.level_nodes(depth, 1); ++j)
          for (int i = 0; i < t.level_nodes(depth, 0); ++i) {
            const int l = int(t.stop[t.node_index(depth, i, j, k)]) - 1;
            if (l < 0) continue;
            const MinMax r = t.node(depth, i, j, k);
            const SceneView& ls = s.level[l];
            const double cell = std::ldexp(1.0, l);
            coarse_split += l > 0 && depth > t.levels - 1 - l;
            part_of_cell += node < cell;
            const int q[3] = {i, j, k};
            double lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
              lo[a] = q[a] * node / cell;
              hi[a] = std::min((q[a] + 1) * node / cell, double(ls.cells[a]));
              ASSERT_LT(lo[a], hi[a]);
            }
            for (int z = 0; z <= 6; ++z)
              for (int y = 0; y <= 6; ++y)
                for (int x = 0; x <= 6; ++x) {
                  const int p[3] = {x, y, z};
                  double yl[3];
                  for (int a = 0; a < 3; ++a)
                    yl[a] = std::min(lo[a] + (hi[a] - lo[a]) * p[a] / 6.0, ls.cells[a] - 1e-9);
                  const double f = spline_at(D, [&](int ci, int cj, int ck) { return double(*ls.grid.at(ci, cj, ck)); }, yl);
                  worst = std::max({worst, double(r.lo) - f, f - double(r.hi)});
                }
          }
    }
    EXPECT_LT(worst, 1e-4) << "D=" << D << " b=" << b; // values up to ~40: a few float ulps
    EXPECT_GT(coarse_split, 0) << "b=" << b;          // coarse levels are split below b cells
    if (b == 1) { // (at b = 2 this view renders only level 1 near the surface: whole cells)
      EXPECT_GT(part_of_cell, 0) << "b=" << b; // down to parts of one cell
    }
  }
}

TEST_P(LodDegree, LeafSizeDoesNotChangeTheImage) {
  // The leaf size only changes how finely the walk skips, not the mixed field: frames with
  // b = 4 and b = 1 (coarse leaves down to a quarter of a cell) agree.
  const int D = GetParam();
  const Vec3<double> c{23.6, 24.2, 23.1};
  const Volume v = ball_volume(48, c);
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  CpuRenderer r(2);
  const Camera cam{{-40, 20, 30}, c, {0, 0, 1}, 30.0, 80, 80};
  LodReconstruction coarse_leaves(h, v, 4), fine_leaves(h, v, 1);
  coarse_leaves.update(cam.eye, 12.0f, 0.075f, r.pool());
  fine_leaves.update(cam.eye, 12.0f, 0.075f, r.pool());
  RenderSettings exact, sampling;
  sampling.method = Method::kSampling;
  sampling.sampling_step = 0.25f;
  for (const RenderSettings& rs : {exact, sampling}) {
    const Frame a = r.render(coarse_leaves, cam, 12.0f, rs), b = r.render(fine_leaves, cam, 12.0f, rs);
    int mismatched = 0, coarse = 0;
    for (std::size_t p = 0; p < a.depth.size(); ++p) {
      const bool ha = std::isfinite(a.depth[p]), hb = std::isfinite(b.depth[p]);
      if (ha != hb) { ++mismatched; continue; }
      if (!ha) continue;
      // sampling: its samples lie on one grid per ray, but bisection brackets depend on leaf ends
      EXPECT_NEAR(a.depth[p], b.depth[p], rs.method == Method::kExact ? 1e-3 : 0.05) << p;
      EXPECT_EQ(a.level[p], b.level[p]);
      coarse += a.level[p] > 0;
    }
    EXPECT_LE(mismatched, 2);
    EXPECT_GT(coarse, 100);
  }
}

// Whether two reconstructions of hierarchy h hold the same valid chunks with the same
// coefficients, the same active chunks, and the same traversal octree (stop flags and ranges).
void expect_same_reconstruction(const WaveletHierarchy& h, const LodReconstruction& a, const LodReconstruction& b,
                                const std::string& frame) {
  const int k = h.chunk();
  for (int l = 0; l <= h.levels(); ++l) {
    const LevelLayout& lay = h.layout(l);
    const std::vector<float>& ca = a.coefficients(l);
    const std::vector<float>& cb = b.coefficients(l);
    for (int cz = 0; cz < lay.chunks[2]; ++cz)
      for (int cy = 0; cy < lay.chunks[1]; ++cy)
        for (int cx = 0; cx < lay.chunks[0]; ++cx) {
          const std::int64_t ci = lay.chunk_index(cx, cy, cz);
          ASSERT_EQ(a.chunk_valid(l, ci), b.chunk_valid(l, ci)) << frame << ", level " << l << " chunk " << ci;
          if (l > 0) {
            ASSERT_EQ(a.chunk_active(l, ci), b.chunk_active(l, ci)) << frame << ", level " << l;
          }
          if (!a.chunk_valid(l, ci)) continue;
          // the chunk's nodes: [(c - 1) k, c k) per axis, within the stored window
          const int c[3] = {cx, cy, cz};
          int lo[3], end[3];
          for (int ax = 0; ax < 3; ++ax) {
            lo[ax] = std::max((c[ax] - 1) * k, -kWaveletMargin);
            end[ax] = std::min(c[ax] * k, lay.hi[ax] + 1);
          }
          for (int z = lo[2]; z < end[2]; ++z)
            for (int y = lo[1]; y < end[1]; ++y)
              for (int x = lo[0]; x < end[0]; ++x) {
                const std::size_t at = (std::size_t(z + kWaveletMargin) * lay.nodes(1) + std::size_t(y + kWaveletMargin)) *
                                           lay.nodes(0) +
                                       std::size_t(x + kWaveletMargin);
                ASSERT_EQ(ca[at], cb[at]) << frame << ", level " << l << " node " << x << " " << y << " " << z;
              }
        }
  }
  const OctreeView& ta = a.view().level[0].tree;
  const OctreeView& tb = b.view().level[0].tree;
  for (std::int64_t i = 0; i < ta.node_count(); ++i) {
    ASSERT_EQ(ta.stop[i], tb.stop[i]) << frame << ", node " << i;
    ASSERT_EQ(ta.nodes[i].lo, tb.nodes[i].lo) << frame << ", node " << i;
    ASSERT_EQ(ta.nodes[i].hi, tb.nodes[i].hi) << frame << ", node " << i;
  }
}

TEST_P(LodDegree, IncrementalEqualsFromScratch) {
  // Frame after frame (the eye moving a little, then far and back; the isovalue and ε changing;
  // chunks going invalid and valid again), the incremental reconstruction holds what one made
  // from scratch for the same frame holds, and redoes no more than it.
  const int D = GetParam();
  const Volume v = ball_volume(40, {18.5, 21.2, 19.9});
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  ThreadPool pool(2);
  LodReconstruction moving(h, v, 4);
  struct Step {
    Vec3<double> eye;
    float iso, epsilon;
    const char* what;
  };
  const Step steps[] = {
      {{-30, 15, 20}, 10.0f, 0.025f, "first frame"},
      {{-28, 22, 24}, 10.0f, 0.025f, "a small move"},
      {{-28, 22, 24}, 14.0f, 0.025f, "another isovalue"},
      {{-28, 22, 24}, 14.0f, 0.0625f, "a coarser ε"},
      {{60, 70, -20}, 6.0f, 0.0375f, "far away"},
      {{-28, 22, 24}, 10.0f, 0.025f, "back"},
      {{-28, 22, 24}, 10.0f, 0.0f, "full resolution"},
      {{-28, 22, 24}, 10.0f, 0.025f, "mixed levels again"},
  };
  for (const Step& s : steps) {
    const LodStats incremental = moving.update(s.eye, s.iso, s.epsilon, pool);
    LodReconstruction fresh(h, v, 4);
    const LodStats scratch = fresh.update(s.eye, s.iso, s.epsilon, pool);
    EXPECT_LE(incremental.chunks_reconstructed, scratch.chunks_reconstructed) << s.what;
    EXPECT_EQ(incremental.chunks_active, scratch.chunks_active) << s.what;
    expect_same_reconstruction(h, moving, fresh, s.what);
    if (::testing::Test::HasFatalFailure()) return;
  }
  LodReconstruction fresh(h, v, 4);
  fresh.update(steps[7].eye, 10.0f, 0.025f, pool);
  CpuRenderer r(2);
  const Camera cam{steps[7].eye, {18, 20, 20}, {0, 0, 1}, 40.0, 48, 48};
  const Frame f1 = r.render(moving, cam, 10.0f, RenderSettings{}), f2 = r.render(fresh, cam, 10.0f, RenderSettings{});
  EXPECT_EQ(f1.depth, f2.depth);
}

TEST_P(LodDegree, Float32FullReconstructionBound) {
  // ε = 0 rebuilds level 0 from float32 details in float32 arithmetic: every sample within
  // 4e-6 of the value range per level (measured with 4 levels: 1.8e-7 of the range for D = 1 up
  // to 1.0e-6 for D = 3).
  const int D = GetParam();
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> u8(0, 255);
  const int nx = 37, ny = 29, nz = 33;
  std::vector<std::uint8_t> samples(std::size_t(nx) * ny * nz);
  for (auto& x : samples) x = std::uint8_t(u8(rng));
  const Volume v = Volume::from_samples(samples.data(), nx, ny, nz, {1, 1, 1}, {0, 0, 0});
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 4, 8);
  LodReconstruction lod(h, v, 4);
  ThreadPool pool(2);
  lod.update({0, 0, 0}, 100.0f, 0.0f, pool);
  const std::vector<float>& c = lod.coefficients(0);
  const LevelLayout& lay = h.layout(0);
  double worst = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const float got = c[(std::size_t(k + kWaveletMargin) * lay.nodes(1) + std::size_t(j + kWaveletMargin)) * lay.nodes(0) +
                            std::size_t(i + kWaveletMargin)];
        worst = std::max(worst, std::abs(double(got) - samples[(std::size_t(k) * ny + j) * nx + i]));
      }
  EXPECT_LT(worst, 4 * 4e-6 * 255.0) << "D=" << D;
  RecordProperty("max_abs_error", std::to_string(worst));
}

TEST_P(LodDegree, ActivationRule) {
  // A chunk is active exactly where the paper's rule holds: its parent is active (or its level
  // is the coarsest), its activation range holds the isovalue, and a node's diameter over the
  // distance from the eye to the chunk's centre exceeds ε. World units, on a volume of unequal
  // spacing away from the origin; even degrees put level-l node m at the dual position
  // 2^l·m + (2^l - 1)/2 (DESIGN §6), odd ones at 2^l·m. The eye is near and ε sweeps a range, so
  // that some chunks' decisions hinge on that shift.
  const int D = GetParam();
  const Vec3<double> spacing{0.7, 1.3, 0.9}, origin{-12, 5, 3.5};
  const Volume v = ball_volume(64, {30, 31, 29}, spacing, origin);
  const WaveletHierarchy h = WaveletHierarchy::build(v, D, 3, 8);
  LodReconstruction lod(h, v, 4);
  ThreadPool pool(2);
  const Vec3<double> eye{-19, 44, 30.5}; // sample (-10, 30, 30)
  const float iso = 15.0f;
  const double node = std::sqrt(spacing.x * spacing.x + spacing.y * spacing.y + spacing.z * spacing.z);
  const auto expect_rule = [&](float epsilon, int l, const int (&c)[3], int& active, int& inactive) {
    const double scale = std::ldexp(1.0, l), dual = D % 2 == 0 ? (scale - 1) / 2 : 0.0;
    double dist2 = 0;
    for (int a = 0; a < 3; ++a) { // chunk c holds nodes (c - 1)·8 .. (c - 1)·8 + 7
      const double centre = origin[a] + spacing[a] * (scale * ((c[a] - 1) * 8 + 3.5) + dual);
      dist2 += (centre - eye[a]) * (centre - eye[a]);
    }
    const double ratio = scale * node / std::sqrt(dist2);
    if (std::abs(ratio - epsilon) < 1e-6) return; // on the threshold: rounding decides
    bool parent = true;
    if (l < h.levels()) {
      const LevelLayout& up = h.layout(l + 1);
      int p[3];
      for (int a = 0; a < 3; ++a) p[a] = std::min(h.chunk_of(half_floor((c[a] - 1) * 8)), up.chunks[a] - 1);
      parent = lod.chunk_active(l + 1, up.chunk_index(p[0], p[1], p[2]));
    }
    const std::int64_t ci = h.layout(l).chunk_index(c[0], c[1], c[2]);
    const bool rule = parent && h.activation_range(l, ci).contains(iso) && ratio > epsilon;
    EXPECT_EQ(lod.chunk_active(l, ci), rule) << "ε " << epsilon << " level " << l << " chunk " << c[0] << " "
                                             << c[1] << " " << c[2];
    ++(rule ? active : inactive);
  };
  for (const float epsilon : {0.02f, 0.03f, 0.04f, 0.05f, 0.065f, 0.08f, 0.1f, 0.13f}) {
    lod.update(eye, iso, epsilon, pool);
    int active = 0, inactive = 0;
    for (int l = h.levels(); l >= 1; --l) {
      const LevelLayout& lay = h.layout(l);
      for (int cz = 0; cz < lay.chunks[2]; ++cz)
        for (int cy = 0; cy < lay.chunks[1]; ++cy)
          for (int cx = 0; cx < lay.chunks[0]; ++cx) expect_rule(epsilon, l, {cx, cy, cz}, active, inactive);
    }
    EXPECT_GT(active, 0) << "ε " << epsilon; // the rule is exercised both ways
    EXPECT_GT(inactive, 0) << "ε " << epsilon;
  }
  // a huge ε activates nothing: the whole frame is the coarsest level
  const LodStats st = lod.update(eye, iso, 1e6f, pool);
  EXPECT_EQ(st.chunks_active, 0);
  EXPECT_EQ(st.chunks_valid, 0);
}

INSTANTIATE_TEST_SUITE_P(Degrees, LodDegree, ::testing::Values(1, 2, 3));

} // namespace
} // namespace waveiso
