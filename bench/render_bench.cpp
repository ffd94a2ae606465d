// Table 3 of the paper on this CPU: frame rates of the CPU renderer at 1024×768 for tri-linear,
// tri-quadratic, tri-cubic and the sampling baseline on the paper's datasets (or the stand-ins of
// the shared data), with Mrays/s, the split of frame time, scene build time, memory, and the time
// to the first frame after an isovalue change; then accuracy of every method against the exact
// analytic sphere, so that speed and quality are compared on the same work.
//
//   render_bench [--quick] [--data DIR] [--json PATH] [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "../src/cpu/render.h"
#include "../src/cpu/render_kernel.h"
#include "cli.h"
#include "datasets.h"
#include "report.h"
#include "table3.h"
#include "timing.h"
#include "waveiso/render/pixel.h"
#include "waveiso/render/trace.h"

namespace waveiso::bench {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}


// ---- the frame-time split -----------------------------------------------------------------------
//
// Partial cell methods stop after one stage and never hit; each ray is traced up to the depth the
// full render found, so every variant walks exactly the same cells. Differences of their times
// give the cost of each stage.
enum class Stage { kWalk, kGather, kTransform, kCompose };

template <Stage S>
struct PartialMethod {
  static constexpr int kDegree = 3;
  bool cell(const SceneView& s, const int (&c)[3], Vec3<float> o, Vec3<float> d, float ta,
            float tb, float iso, RayHit&) const {
    // Every stage's result goes through do_not_optimize: all variants return false, so the
    // compiler could otherwise drop the work whose only effect is the choice of a return path.
    if constexpr (S == Stage::kWalk) {
      do_not_optimize(&c);
      return false;
    }
    const BSplineCell<3, float> cell = gather_cell<3, float>(s.grid, c[0], c[1], c[2]);
    bool pass = may_contain(cell, iso);
    do_not_optimize(&pass);
    if (!pass || S == Stage::kGather) return false;
    const ScaledBernsteinCell<3, float> sb = to_scaled_bernstein(cell);
    pass = may_contain(sb, iso);
    do_not_optimize(&pass);
    if (!pass || S == Stage::kTransform) return false;
    CellSegment<float> seg;
    const Vec3<float> pa = o + ta * d, pb = o + tb * d;
    for (int a = 0; a < 3; ++a) {
      seg.u0[a] = pa[a] - float(c[a]);
      seg.u1[a] = pb[a] - float(c[a]);
    }
    const Bernstein<9, float> g = minus_iso<3>(unscale(compose_scaled_bernstein<2>(sb, seg)), iso);
    do_not_optimize(&g);
    return false;
  }
};

// Counts the work of a tri-cubic frame per ray: leaves and cells visited, cells whose B-spline
// range and whose Bernstein range hold the isovalue (what is transformed, what is composed).
struct WorkCounter {
  static constexpr int kDegree = 3;
  mutable long long cells = 0, bspline_pass = 0, bernstein_pass = 0;
  bool cell(const SceneView& s, const int (&c)[3], Vec3<float>, Vec3<float>, float, float, float iso,
            RayHit&) const {
    ++cells;
    const BSplineCell<3, float> cell = gather_cell<3, float>(s.grid, c[0], c[1], c[2], iso);
    if (!may_contain(cell, 0.0f)) return false;
    ++bspline_pass;
    if (may_contain(to_scaled_bernstein(cell), 0.0f)) ++bernstein_pass;
    return false;
  }
};

template <class Method>
double trace_all_ms(const Volume& v, const Octree& tree, const Camera& cam, float iso,
                    const std::vector<float>& depth, const Method& m) {
  SceneView scene;
  scene.grid = v.grid();
  scene.tree = tree.view();
  for (int a = 0; a < 3; ++a) scene.cells[a] = v.size(a) - 1;
  const CameraFrame cf = make_camera_frame(cam);
  const Vec3<float> o{float((cam.eye.x - v.origin().x) / v.spacing().x),
                      float((cam.eye.y - v.origin().y) / v.spacing().y),
                      float((cam.eye.z - v.origin().z) / v.spacing().z)};
  const auto t0 = Clock::now();
  for (int r = 0; r < cam.height; ++r)
    for (int c = 0; c < cam.width; ++c) {
      const Vec3<double> dw = cf.direction(r, c);
      const Vec3<float> d{float(dw.x / v.spacing().x), float(dw.y / v.spacing().y), float(dw.z / v.spacing().z)};
      const float t_end = depth[std::size_t(r) * cam.width + c];
      const RayHit h = trace_first_hit(scene, o, d, 0.0f, t_end, iso, m);
      do_not_optimize(&h);
    }
  return ms_since(t0);
}

double median_render_ms(CpuRenderer& r, const Volume& v, const Octree& t, const Camera& cam,
                        float iso, const RenderSettings& s, int reps, Frame* keep = nullptr) {
  std::vector<double> ms;
  Frame f = r.render(v, t, cam, iso, s); // warm-up
  for (int i = 0; i < reps; ++i) {
    f = r.render(v, t, cam, iso, s);
    ms.push_back(f.render_ms);
  }
  std::sort(ms.begin(), ms.end());
  if (keep) *keep = std::move(f);
  return ms[ms.size() / 2];
}

// ---- A/B frame times ---------------------------------------------------------------------------
//
// Frame times of two settings from frames that alternate in one run (which one goes first
// alternates too), so that both see the same load; the ratio is the median of the pairs'.
struct FramePair {
  double a_ms, b_ms, ratio; // ratio: b / a
};

FramePair frame_pair(CpuRenderer& r, const Volume& v, const Octree& t, const Camera& cam, float iso,
                     const RenderSettings& a, const RenderSettings& b, int pairs) {
  r.render(v, t, cam, iso, a); // warm-up
  r.render(v, t, cam, iso, b);
  std::vector<double> ta, tb, q;
  for (int i = 0; i < pairs; ++i) {
    const bool b_first = i % 2 == 1;
    const double x = r.render(v, t, cam, iso, b_first ? b : a).render_ms;
    const double y = r.render(v, t, cam, iso, b_first ? a : b).render_ms;
    ta.push_back(b_first ? y : x);
    tb.push_back(b_first ? x : y);
    q.push_back(tb.back() / ta.back());
  }
  auto median = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x[x.size() / 2];
  };
  return {median(ta), median(tb), median(q)};
}

// A pair as a table cell, "a / b (ratio)", and as a JSON record naming its two sides.
std::string pair_cell(const FramePair& p) {
  return fmt(p.a_ms, 3) + " / " + fmt(p.b_ms, 3) + " (" + fmt(p.ratio, 3) + ")";
}
Json pair_json(const std::string& dataset, const std::string& method, const char* a_key, const char* b_key,
               const FramePair& p) {
  return Json::object().set("dataset", dataset).set("method", method).set(a_key, p.a_ms).set(b_key, p.b_ms)
      .set("ratio", p.ratio);
}

// ---- ray packets by cell size ---------------------------------------------------------------------
//
// Whether packets pay depends on how many pixels a cell spans (RenderSettings::
// packet_min_cell_pixels): the same view at smaller images, every listed block in packets.
constexpr double kPacketImageScales[4] = {0.5, 0.625, 0.78125, 1.0};

// Pixels a cell spans at the volume's centre (cpu::cell_pixels' measure at the target's depth).
double centre_cell_pixels(const Volume& v, const Camera& c) {
  const Vec3<double> sp = v.spacing();
  const double cell = std::min(sp.x, std::min(sp.y, sp.z));
  return cell / (length(c.target - c.eye) * 2.0 * make_camera_frame(c).scale_y / c.height);
}

// ---- octree leaf size ----------------------------------------------------------------------------

constexpr int kLeafSizes[4] = {2, 4, 8, 16};

// Frame times with octrees of the leaf sizes kLeafSizes (default settings), from rounds that render
// every size once, the first size rotating, so that all sizes see the same load: per size the
// median ms and the median over the rounds of its ratio to b = Octree::kDefaultLeafCells.
struct LeafSizeTimes {
  double ms[4], ratio[4];
  std::size_t octree_bytes[4];
};

LeafSizeTimes leaf_size_times(CpuRenderer& r, const Volume& v, const Camera& cam, float iso, int degree,
                              int rounds) {
  std::vector<Octree> trees;
  for (int b : kLeafSizes) trees.push_back(Octree::build(v.grid(), degree, b));
  const int reference = int(std::find(std::begin(kLeafSizes), std::end(kLeafSizes), Octree::kDefaultLeafCells) -
                            std::begin(kLeafSizes));
  for (const Octree& t : trees) r.render(v, t, cam, iso, RenderSettings{}); // warm-up
  std::vector<double> ms[4], ratio[4];
  for (int round = 0; round < rounds; ++round) {
    double x[4];
    for (int k = 0; k < 4; ++k) {
      const int i = (round + k) % 4;
      x[i] = r.render(v, trees[i], cam, iso, RenderSettings{}).render_ms;
    }
    for (int i = 0; i < 4; ++i) {
      ms[i].push_back(x[i]);
      ratio[i].push_back(x[i] / x[reference]);
    }
  }
  auto median = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x[x.size() / 2];
  };
  LeafSizeTimes out;
  for (int i = 0; i < 4; ++i) {
    out.ms[i] = median(ms[i]);
    out.ratio[i] = median(ratio[i]);
    out.octree_bytes[i] = trees[i].memory_bytes();
  }
  return out;
}

// ---- the transformed-cell cache ------------------------------------------------------------------

FramePair cache_pair(CpuRenderer& r, const Volume& v, const Octree& t, const Camera& cam, float iso, int pairs) {
  RenderSettings plain, cached;
  plain.cell_cache = false;
  cached.cell_cache = true;
  return frame_pair(r, v, t, cam, iso, plain, cached, pairs);
}

// ---- block culling -------------------------------------------------------------------------------

// A frame's pixel rays in the volume's cell frame, as the renderer sets them up for its blocks.
struct BlockRays {
  CameraFrame frame;
  Vec3<double> inv_spacing;
  PixelRays rays;
};

BlockRays block_rays(const Volume& v, const Camera& cam, int degree) {
  const CameraFrame cf = make_camera_frame(cam);
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  return {cf, inv,
          degree == 1   ? make_pixel_rays<1>(cf, v.origin(), inv)
          : degree == 2 ? make_pixel_rays<2>(cf, v.origin(), inv)
                        : make_pixel_rays<3>(cf, v.origin(), inv)};
}

// The share of pixels whose block of `block`² pixels is culled (accel/ray_cone.h), as the
// renderer tiles the frame.
double culled_share(const Volume& v, const Octree& tree, const Camera& cam, float iso, int block, int degree) {
  const auto [cf, inv, rays] = block_rays(v, cam, degree);
  const OctreeView view = tree.view();
  long long culled = 0;
  for (int r0 = 0; r0 < cam.height; r0 += block)
    for (int c0 = 0; c0 < cam.width; c0 += block) {
      const int r1 = std::min(r0 + block, cam.height), c1 = std::min(c0 + block, cam.width);
      if (!cone_leaf_span(view, make_tile_cone(cf, rays.eye, inv, r0, r1, c0, c1), iso).any)
        culled += (long long)(r1 - r0) * (c1 - c0);
    }
  return double(culled) / (double(cam.width) * cam.height);
}

// The leaf lists of a frame's blocks of cpu::kTile² pixels (accel/leaf_list.h), as the renderer
// makes them: of the blocks with leaves, the mean list length and the share of those the lists
// hold (the others' rays walk the octree).
std::pair<double, double> list_stats(const Volume& v, const Octree& tree, const Camera& cam, float iso, int degree) {
  const auto [cf, inv, rays] = block_rays(v, cam, degree);
  const OctreeView view = tree.view();
  LeafList list;
  long long blocks = 0, complete = 0, length = 0;
  for (int r0 = 0; r0 < cam.height; r0 += cpu::kTile)
    for (int c0 = 0; c0 < cam.width; c0 += cpu::kTile) {
      const int r1 = std::min(r0 + cpu::kTile, cam.height), c1 = std::min(c0 + cpu::kTile, cam.width);
      if (!block_leaves(view, cf, rays.eye, inv, iso, r0, r1, c0, c1, list).any()) continue;
      ++blocks;
      complete += list.complete ? 1 : 0;
      length += list.count;
    }
  if (blocks == 0) return {0.0, 0.0};
  return {double(length) / double(blocks), double(complete) / double(blocks)};
}

// The cache's lookups and misses over a frame, tile by tile as the renderer's rays traced alone
// do (one cache of kEntries per tile, tiles of cpu::kTile pixels), single-threaded; a packet
// looks a cell up once for its rays.
template <int D, int kEntries>
std::pair<long long, long long> cache_counts(const Volume& v, const Octree& tree, const Camera& cam, float iso) {
  SceneView scene;
  scene.grid = v.grid();
  scene.tree = tree.view();
  for (int a = 0; a < 3; ++a) scene.cells[a] = cell_count<D>(v.size(a));
  const PixelRays rays = make_pixel_rays<D>(make_camera_frame(cam), v.origin(),
                                            {1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z});
  const ExactMethod<D, Composition::kSB2, RootFinder::kLR81> exact{RenderSettings{}.roots};
  long long lookups = 0, misses = 0;
  for (int ty = 0; ty < cam.height; ty += cpu::kTile)
    for (int tx = 0; tx < cam.width; tx += cpu::kTile) {
      cpu::TransformedCellCache<Composition::kSB2, D, kEntries> cache;
      const cpu::CachedExactMethod<D, Composition::kSB2, RootFinder::kLR81, kEntries> m{exact, &cache};
      for (int r = ty; r < std::min(ty + cpu::kTile, cam.height); ++r)
        for (int c = tx; c < std::min(tx + cpu::kTile, cam.width); ++c) {
          const RayHit h = trace_first_hit(scene, rays.eye, rays.cell_direction(rays.world_direction(r, c)),
                                           0.0f, std::numeric_limits<float>::infinity(), iso, m);
          do_not_optimize(&h);
        }
      lookups += cache.lookups();
      misses += cache.misses();
    }
  return {lookups, misses};
}

template <int D>
std::string hit_rates(const Volume& v, const Octree& tree, const Camera& cam, float iso, Json& j) {
  std::string out;
  Json js = Json::array();
  auto add = [&](int entries, std::pair<long long, long long> lm) {
    const double rate = lm.first ? 1.0 - double(lm.second) / double(lm.first) : 0.0;
    out += (out.empty() ? "" : " / ") + fmt(100.0 * rate, 3) + " %";
    js.push(Json::object().set("entries", entries).set("lookups", double(lm.first)).set("misses", double(lm.second)));
  };
  add(256, cache_counts<D, 256>(v, tree, cam, iso));
  add(512, cache_counts<D, 512>(v, tree, cam, iso));
  add(1024, cache_counts<D, 1024>(v, tree, cam, iso));
  j.set("hit_rates", js);
  return out;
}

// ---- accuracy on the analytic sphere ------------------------------------------------------------

struct Accuracy {
  std::string method;
  double ms;
  long long mask_diff, compared;
  double max_err, mean_err;
};

Accuracy sphere_accuracy(CpuRenderer& r, const std::string& name, int degree, const RenderSettings& s,
                         int n, int w, int h, int reps) {
  // F_i = |i - c|² is, as a B-spline of degree 2 or 3, |x - c|² + (d+1)/4: the sphere of radius R.
  const Vec3<double> c{0.5 * (n - 1) + 0.21, 0.5 * (n - 1) - 0.37, 0.5 * (n - 1) + 0.13};
  const double R = 0.31 * n;
  std::vector<float> f(std::size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        f[(std::size_t(k) * n + j) * n + i] = float((i - c.x) * (i - c.x) + (j - c.y) * (j - c.y) + (k - c.z) * (k - c.z));
  const Volume v = Volume::from_samples(f.data(), n, n, n, {1, 1, 1}, {0, 0, 0});
  const Octree tree = Octree::build(v.grid(), degree, Octree::kDefaultLeafCells);
  const Camera cam = framing_camera(v, w, h);
  const float iso = float(R * R + (degree + 1) / 4.0);
  Frame fr;
  const double ms = median_render_ms(r, v, tree, cam, iso, s, reps, &fr);
  const CameraFrame cf = make_camera_frame(cam);
  Accuracy a{name, ms, 0, 0, 0, 0};
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const Vec3<double> d = cf.direction(row, col), o = cam.eye - c;
      const double B = 2 * dot(o, d), C = dot(o, o) - R * R, disc = B * B - 4 * C;
      const double ref = disc < 0 ? INFINITY : (-B - std::sqrt(disc)) / 2;
      const float got = fr.depth[std::size_t(row) * w + col];
      if (std::isinf(ref) != std::isinf(got)) {
        ++a.mask_diff;
        continue;
      }
      if (std::isinf(ref)) continue;
      const double e = std::abs(double(got) - ref);
      a.max_err = std::max(a.max_err, e);
      a.mean_err += e;
      ++a.compared;
    }
  if (a.compared) a.mean_err /= double(a.compared);
  return a;
}

int run(int argc, char** argv) {
  int threads = 0;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = std::atoi(argv[++i]);
    else rest.push_back(argv[i]);
  }
  const BenchOptions opt = parse_options(int(rest.size()), rest.data(), "render");
  const int W = opt.quick ? 256 : 1024, H = opt.quick ? 192 : 768, reps = opt.quick ? 1 : 9;
  const int pairs = opt.quick ? 2 : 5; // alternating pairs (or rounds) of the A/B tables
  CpuRenderer renderer(threads);
  std::cout << "# Table 3: CPU renderer, " << W << "x" << H << ", " << renderer.threads()
            << " threads\n\ncpu: " << cpu_model() << "\ncompiler: " << compiler_name()
            << "\nflags: " << WAVEISO_BENCH_CXX_FLAGS << "\nload average: " << load_average() << "\n";

  Json results = Json::array();
  Table fps{"Frames per second (paper: GTX 285) and Mrays/s", {"dataset", "stands for", "tri-linear", "tri-quadratic", "tri-cubic", "sampling (tri-cubic, 0.5 voxel)"}, {}};
  Table detail{"Scene, memory, isovalue change, frame-time split (tri-cubic, single thread, without the transformed-cell cache and block culling)", {"dataset", "hits", "volume build ms", "octree build ms (d=3)", "bytes/voxel", "first frame after iso change ms", "octree + cell walk", "cell gather + B-spline range", "basis transform", "composition", "roots+normal+shading"}, {}};
  Table work{"Work per ray, tri-cubic frame (rays traced up to their hit)", {"dataset", "leaves with the isovalue", "cells visited", "pass B-spline range (transformed)", "pass Bernstein range (composed)", "hits"}, {}};
  Table cache{"Transformed-cell cache (SB2 + LR81): frame ms without / with, alternating frames, median of 5 pairs", {"dataset", "degree", "ms without", "ms with", "with / without (median of pairs)", "hit rate, 256 / 512 / 1024 entries (renderer: " + std::to_string(cpu::kCellCacheEntries) + ")", "KiB per thread"}, {}};
  Json jcache = Json::array();
  Table culling{"Block culling (accel/ray_cone.h), rays traced alone: frame ms without, and with blocks of 4, 8, 16 pixels (with / without, median of 5 alternating pairs), share of pixels culled", {"dataset", "method", "ms without", "blocks of 4", "blocks of 8", "blocks of 16"}, {}};
  Json jculling = Json::array();
  Table isa{"Instruction set (cpu_isa.h): frame ms of the baseline code and of the AVX2 twins (twin / baseline, median of 5 alternating pairs; the same frames)", {"dataset", "tri-linear", "tri-quadratic", "tri-cubic", "sampling"}, {}};
  Json jisa = Json::array();
  Table lists{"Leaf lists (accel/leaf_list.h), rays traced alone: frame ms with the rays' own octree walks / with their blocks' lists (listed / walked, median of 5 alternating pairs; the same frames), mean list length and share of blocks listed", {"dataset", "tri-linear", "tri-quadratic", "tri-cubic", "sampling"}, {}};
  Json jlists = Json::array();
  Table packets{"Ray packets (cpu/ray_packet.h): frame ms with rays traced alone / in packets of 8 (packets / alone, median of 5 alternating pairs; the same frames)", {"dataset", "tri-linear", "tri-quadratic", "tri-cubic"}, {}};
  Json jpackets = Json::array();
  Table packet_sizes{"Ray packets by cell size: the view at smaller images, pixels a cell spans at the volume's centre: frame ms with rays traced alone / with every listed block in packets (packets / alone, median of 5 alternating pairs)", {"dataset", "degree", "image 1/2", "image 5/8", "image 25/32", "image 1"}, {}};
  Json jpacket_sizes = Json::array();
  Table leaves{"Octree leaf size b (cells per leaf side): frame ms, median of 5 rounds that render every b in turn (b / b = " + std::to_string(Octree::kDefaultLeafCells) + ": median of the rounds' ratios), octree bytes/voxel", {"dataset", "degree", "b = 2", "b = 4", "b = 8", "b = 16"}, {}};
  int column = 0;
  const Clock::time_point bench_start = Clock::now();
  for (const Dataset& ds : kDatasets) {
    const int col = column++;
    if (opt.quick && col >= 2) break; // CI smoke run: the two small volumes
    double volume_ms = 0;
    const std::optional<Volume> loaded = load_dataset(ds, opt.data_dir, volume_ms);
    if (!loaded) continue;
    const Volume& v = *loaded;
    const std::size_t count = std::size_t(ds.n[0]) * ds.n[1] * ds.n[2];
    auto t0 = Clock::now();
    const Camera cam = framing_camera(v, W, H);
    std::vector<std::string> row{ds.label, ds.paper_column}, isa_row{ds.label}, list_row{ds.label}, packet_row{ds.label};
    Json jd = Json::object().set("dataset", ds.label).set("iso", ds.iso).set("width", W).set("height", H);
    double octree3_ms = 0;
    std::size_t octree3_bytes = 0;
    Frame cubic;
    static const char* names[] = {"tri-linear", "tri-quadratic", "tri-cubic", "sampling"};
    for (int m = 0; m < 4; ++m) {
      const int degree = m < 3 ? m + 1 : 3;
      t0 = Clock::now();
      const Octree tree = Octree::build(v.grid(), degree, Octree::kDefaultLeafCells);
      const double tree_ms = ms_since(t0);
      RenderSettings s;
      if (m == 3) s.method = Method::kSampling;
      Frame f;
      const double ms = median_render_ms(renderer, v, tree, cam, ds.iso, s, reps, &f);
      const double mrays = double(f.rays) / (ms * 1e3);
      row.push_back(fmt(1000.0 / ms, 3) + " fps (" + fmt(kPaperFps[m][col], 3) + "), " + fmt(mrays, 3) + " Mrays/s");
      jd.set(names[m], Json::object().set("ms", ms).set("fps", 1000.0 / ms).set("mrays_per_s", mrays)
                           .set("hits", double(f.hits)).set("paper_fps", kPaperFps[m][col]));
      { // block culling: off against blocks of 4, 8 and 16 pixels, alternating frames, rays
        // traced alone (without culling there are no lists, so no packets)
        RenderSettings off = s;
        off.packets = false;
        off.cull_block = 0;
        std::vector<std::string> crow{ds.label, names[m]};
        Json jb = Json::array();
        double off_ms = 0;
        for (int block : {4, 8, 16}) {
          RenderSettings on = off;
          on.cull_block = block;
          const FramePair p = frame_pair(renderer, v, tree, cam, ds.iso, off, on, pairs);
          if (block == 4) off_ms = p.a_ms;
          const double share = culled_share(v, tree, cam, ds.iso, block, degree);
          crow.push_back(fmt(p.b_ms, 3) + " (" + fmt(p.ratio, 3) + "), " + fmt(100.0 * share, 3) + " %");
          jb.push(Json::object().set("block", block).set("off_ms", p.a_ms).set("on_ms", p.b_ms).set("ratio", p.ratio)
                      .set("culled_pixel_share", share));
        }
        crow.insert(crow.begin() + 2, fmt(off_ms, 3));
        culling.rows.push_back(crow);
        jculling.push(Json::object().set("dataset", ds.label).set("method", names[m]).set("blocks", jb));
      }
      { // the blocks' leaf lists against the rays' own walks
        RenderSettings alone = s; // rays traced alone both ways (packets need the lists)
        alone.packets = false;
        RenderSettings walked = alone;
        walked.leaf_lists = false;
        const FramePair p = frame_pair(renderer, v, tree, cam, ds.iso, walked, alone, pairs);
        const auto [length, listed] = list_stats(v, tree, cam, ds.iso, degree);
        list_row.push_back(pair_cell(p) + ", " + fmt(length, 3) + " leaves, " + fmt(100.0 * listed, 3) + " %");
        jlists.push(pair_json(ds.label, names[m], "walked_ms", "listed_ms", p)
                        .set("mean_list_length", length)
                        .set("listed_block_share", listed));
      }
      if (m < 3) { // packets of 8 rays against rays traced alone
        RenderSettings alone = s;
        alone.packets = false;
        const FramePair p = frame_pair(renderer, v, tree, cam, ds.iso, alone, s, pairs);
        packet_row.push_back(pair_cell(p));
        jpackets.push(pair_json(ds.label, names[m], "alone_ms", "packets_ms", p));
        RenderSettings everywhere = s;
        everywhere.packet_min_cell_pixels = 0.0;
        std::vector<std::string> size_row{ds.label, names[m]};
        for (double scale : kPacketImageScales) {
          const Camera c = framing_camera(v, int(W * scale), int(H * scale));
          const FramePair q = frame_pair(renderer, v, tree, c, ds.iso, alone, everywhere, pairs);
          const double px = centre_cell_pixels(v, c);
          size_row.push_back(fmt(px, 2) + " px: " + pair_cell(q));
          jpacket_sizes.push(pair_json(ds.label, names[m], "alone_ms", "packets_ms", q)
                                 .set("width", c.width).set("cell_pixels", px));
        }
        packet_sizes.rows.push_back(size_row);
      }
      // the twins against the baseline code; not in a -march=native build of this benchmark
      // (WAVEISO_BENCH_NATIVE), whose own copies of the library's inline functions may be the
      // ones linked, making the "baseline" frames AVX2 code too
#ifndef __AVX2__
      if (cpu::best_cpu_isa() == cpu::CpuIsa::kAvx2) {
        RenderSettings base = s;
        base.avx2 = false;
        const FramePair p = frame_pair(renderer, v, tree, cam, ds.iso, base, s, pairs);
        isa_row.push_back(pair_cell(p));
        jisa.push(pair_json(ds.label, names[m], "baseline_ms", "avx2_ms", p));
      }
#endif
      if (m == 1 || m == 2) { // the renderer caches degrees 2 and 3 (cpu/render_kernel.h)
        const FramePair p = cache_pair(renderer, v, tree, cam, ds.iso, pairs);
        Json jc = Json::object().set("dataset", ds.label).set("degree", degree).set("plain_ms", p.a_ms)
                      .set("cached_ms", p.b_ms).set("ratio", p.ratio);
        const std::string rates = degree == 2 ? hit_rates<2>(v, tree, cam, ds.iso, jc)
                                              : hit_rates<3>(v, tree, cam, ds.iso, jc);
        const std::size_t bytes = degree == 2 ? sizeof(cpu::TransformedCellCache<Composition::kSB2, 2>)
                                              : sizeof(cpu::TransformedCellCache<Composition::kSB2, 3>);
        jc.set("cache_bytes_per_thread", double(bytes));
        jcache.push(jc);
        cache.rows.push_back({ds.label, std::to_string(degree), fmt(p.a_ms, 3), fmt(p.b_ms, 3),
                              fmt(p.ratio, 3), rates, fmt(double(bytes) / 1024.0, 3)});
      }
      if (m == 2) {
        octree3_ms = tree_ms;
        octree3_bytes = tree.memory_bytes();
        cubic = std::move(f);
        // the split, single-threaded, on the rays of this very frame
        {
          const WorkCounter counter;
          trace_all_ms(v, tree, cam, ds.iso, cubic.depth, counter);
          long long leaf_visits = 0;
          const CameraFrame cf = make_camera_frame(cam);
          const Vec3<float> eye{float(cam.eye.x), float(cam.eye.y), float(cam.eye.z)};
          for (int r = 0; r < H; ++r)
            for (int c = 0; c < W; ++c) {
              const Vec3<double> dw = cf.direction(r, c);
              traverse_octree(tree.view(), eye, Vec3<float>{float(dw.x), float(dw.y), float(dw.z)}, 0.0f,
                              cubic.depth[std::size_t(r) * W + c], ds.iso,
                              [&](int, int, int, float, float) { ++leaf_visits; return false; });
            }
          const double rays = double(W) * H;
          work.rows.push_back({ds.label, fmt(double(leaf_visits) / rays, 3), fmt(double(counter.cells) / rays, 3),
                               fmt(double(counter.bspline_pass) / rays, 3), fmt(double(counter.bernstein_pass) / rays, 3),
                               fmt(double(cubic.hits) / rays, 3)});
        }
        const double t_walk = trace_all_ms(v, tree, cam, ds.iso, cubic.depth, PartialMethod<Stage::kWalk>{});
        const double t_trav = trace_all_ms(v, tree, cam, ds.iso, cubic.depth, PartialMethod<Stage::kGather>{});
        const double t_tran = trace_all_ms(v, tree, cam, ds.iso, cubic.depth, PartialMethod<Stage::kTransform>{});
        const double t_comp = trace_all_ms(v, tree, cam, ds.iso, cubic.depth, PartialMethod<Stage::kCompose>{});
        CpuRenderer single(1);
        RenderSettings uncached; // the partial methods do every cell's and every ray's work anew, as it does
        uncached.cell_cache = false;
        uncached.cull_block = 0;
        uncached.avx2 = false; // the partial traces above are the baseline code too
        const double t_full = median_render_ms(single, v, tree, cam, ds.iso, uncached, 1);
        auto pct = [&](double x) { return fmt(100.0 * std::max(x, 0.0) / t_full, 2) + " %"; };
        // first frame after an isovalue change: the octree stores min/max only, so a new
        // isovalue needs no rebuild; the next frame is one render
        RenderSettings s3;
        const float new_iso = ds.iso * 1.1f;
        t0 = Clock::now();
        const Frame changed = renderer.render(v, tree, cam, new_iso, s3);
        const double first_ms = ms_since(t0);
        detail.rows.push_back({ds.label, fmt_int(cubic.hits), fmt(volume_ms, 3), fmt(tree_ms, 3),
                               fmt(double(v.memory_bytes() + tree.memory_bytes()) / double(count), 3),
                               fmt(first_ms, 4), pct(t_walk), pct(t_trav - t_walk), pct(t_tran - t_trav), pct(t_comp - t_tran), pct(t_full - t_comp)});
        jd.set("split_single_thread_ms", Json::object().set("walk", t_walk).set("gather", t_trav - t_walk).set("transform", t_tran - t_trav)
                   .set("composition", t_comp - t_tran).set("full", t_full));
        jd.set("first_frame_after_iso_change_ms", first_ms).set("hits_after_change", double(changed.hits));
      }
    }
    Json jleaf = Json::array();
    for (int degree : {1, 3}) {
      const LeafSizeTimes lt = leaf_size_times(renderer, v, cam, ds.iso, degree, pairs);
      std::vector<std::string> leaf_row{ds.label, names[degree - 1]};
      for (int i = 0; i < 4; ++i) {
        leaf_row.push_back(fmt(lt.ms[i], 3) + " (" + fmt(lt.ratio[i], 3) + "), " +
                           fmt(double(lt.octree_bytes[i]) / double(count), 2) + " B");
        jleaf.push(Json::object().set("degree", degree).set("b", kLeafSizes[i]).set("ms", lt.ms[i])
                       .set("ratio_to_default", lt.ratio[i]).set("octree_bytes", double(lt.octree_bytes[i])));
      }
      leaves.rows.push_back(leaf_row);
    }
    jd.set("leaf_sizes", jleaf);
    jd.set("volume_build_ms", volume_ms).set("octree_build_ms_d3", octree3_ms)
        .set("bytes_per_voxel", double(v.memory_bytes() + octree3_bytes) / double(count));
    results.push(jd);
    fps.rows.push_back(row);
    if (isa_row.size() > 1) isa.rows.push_back(isa_row);
    lists.rows.push_back(list_row);
    packets.rows.push_back(packet_row);
    if (cubic.hits == 0) {
      std::cerr << "render_bench: no hits on " << ds.label << " at iso " << ds.iso << ": wrong data or camera\n";
      return 1;
    }
    // The tables come at the end, once every dataset is measured: say how far the run is.
    std::cerr << "render_bench: " << ds.label << " measured, "
              << std::chrono::duration<double>(Clock::now() - bench_start).count() << " s so far\n";
  }
  fps.print();
  detail.print();
  work.print();
  leaves.print();
  cache.print();
  culling.print();
  lists.print();
  packets.print();
  packet_sizes.print();
  if (isa.rows.empty()) std::cout << "\nInstruction set: no baseline code to compare the AVX2 twins with (no twins, or a -march=native build)\n";
  else isa.print();

  // accuracy against the analytic sphere
  const int n = opt.quick ? 48 : 128, w = opt.quick ? 160 : 512, h = opt.quick ? 120 : 384;
  Table acc{"Accuracy on the analytic sphere (r² field " + std::to_string(n) + "³, " + std::to_string(w) + "x" + std::to_string(h) + ", R = 0.31 n)", {"method", "ms", "hit pixels differing", "max depth error (voxels)", "mean depth error (voxels)"}, {}};
  Json jacc = Json::array();
  std::vector<Accuracy> rows;
  for (int d : {2, 3}) rows.push_back(sphere_accuracy(renderer, "exact, degree " + std::to_string(d) + " (SB2 + LR81)", d, RenderSettings{}, n, w, h, reps));
  for (float step : {0.25f, 0.5f, 1.0f, 2.0f}) {
    RenderSettings s;
    s.method = Method::kSampling;
    s.sampling_step = step;
    rows.push_back(sphere_accuracy(renderer, "sampling, degree 3, step " + fmt(step, 2) + " voxel", 3, s, n, w, h, reps));
  }
  for (const Accuracy& a : rows) {
    acc.rows.push_back({a.method, fmt(a.ms, 3), fmt_int(a.mask_diff), fmt(a.max_err, 2), fmt(a.mean_err, 2)});
    jacc.push(Json::object().set("method", a.method).set("ms", a.ms).set("mask_diff", double(a.mask_diff))
                  .set("max_err", a.max_err).set("mean_err", a.mean_err));
    if (a.method.rfind("exact", 0) == 0 && (a.max_err > 1e-2 || a.mask_diff > 8)) {
      std::cerr << "render_bench: exact method off the analytic sphere (" << a.method << ")\n";
      return 1;
    }
  }
  acc.print();
  write_json(opt.json_path, Json::object().set("machine", machine_json()).set("threads", renderer.threads())
                                .set("datasets", results).set("cell_cache", jcache).set("block_culling", jculling).set("cpu_isa", jisa).set("leaf_lists", jlists).set("ray_packets", jpackets).set("packet_cell_sizes", jpacket_sizes).set("sphere_accuracy", jacc));
  return 0;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::run(argc, argv); }
