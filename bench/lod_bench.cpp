// Table 4 of the paper on this CPU: view-dependent wavelet reconstruction (paper §3.5). For a
// 128³ and a 256³ volume, tri-cubic, 1024×768, and a sweep of the threshold ε: reconstruction
// time (from scratch, and incremental after a small camera move), rendering time, the image MSE
// against the full-resolution frame over coloured pixels (×10³, as the paper), and the fraction
// of chunks active; then the hierarchy's memory and preprocessing time. The plain
// single-resolution renderer's frame is timed right before each multiresolution frame for the
// ratio (median over the repetitions of these pairs).
//
//   lod_bench [--quick] [--data DIR] [--json PATH]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "../src/cpu/lod_reconstruction.h"
#include "../src/cpu/render.h"
#include "cli.h"
#include "datasets.h"
#include "report.h"
#include "waveiso/render/trace_lod.h"

namespace waveiso::bench {
namespace {

// The paper's Table 4 (Dragon 128³ on a GTX 285): columns full, 6(b) .. 6(e).
const double kPaperReconstructMs[] = {7.23, 8.72, 9.25, 6.11, 6.92};
const double kPaperRenderMs[] = {225, 219, 161, 115, 89.3};
const double kPaperMse[] = {0, 24, 45, 57, 176};
const double kPaperChunks[] = {100, 73, 40, 12, 6};

// MSE ×10³ of the shaded RGB (in [0, 1]) over pixels coloured in either frame.
double image_mse(const Frame& a, const Frame& b) {
  double sum = 0;
  long long n = 0;
  for (std::size_t p = 0; p < a.depth.size(); ++p) {
    if (a.rgba[4 * p + 3] == 0 && b.rgba[4 * p + 3] == 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = (a.rgba[4 * p + c] - b.rgba[4 * p + c]) / 255.0;
      sum += d * d;
    }
    ++n;
  }
  return n ? 1e3 * sum / (3.0 * double(n)) : 0.0;
}

// The framing camera of bench/table3.h aimed at the isosurface rather than the box: centred on
// the bounding box of the samples above iso and just containing its bounding sphere, so that
// the surface fills the frame as the paper's Figure 6 dragon does (framing the whole box leaves
// 95 % of hydrogen's rays empty, and their traversal, not the surface, sets the frame time).
Camera surface_camera(const Volume& v, float iso, int w, int h) {
  const CoefficientGrid g = v.grid();
  int lo[3] = {v.size(0), v.size(1), v.size(2)}, hi[3] = {-1, -1, -1};
  for (int k = 0; k < v.size(2); ++k)
    for (int j = 0; j < v.size(1); ++j)
      for (int i = 0; i < v.size(0); ++i)
        if (*g.at(i, j, k) >= iso) {
          const int p[3] = {i, j, k};
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
          }
        }
  if (hi[0] < 0) return framing_camera(v, w, h);
  Vec3<double> a, b;
  for (int x = 0; x < 3; ++x) {
    a[x] = v.origin()[x] + lo[x] * v.spacing()[x];
    b[x] = v.origin()[x] + hi[x] * v.spacing()[x];
  }
  const Vec3<double> centre = 0.5 * (a + b);
  const double radius = 0.5 * length(b - a) + 1.0, fov = 30.0;
  const Vec3<double> dir = normalize(Vec3<double>{1.0, -1.3, 0.9});
  return Camera{centre + radius / std::sin(fov * 3.14159265358979 / 360.0) * dir, centre, {0, 0, 1}, fov, w, h};
}

// Per ray, over every 4th pixel of the frame: cells visited, cells whose B-spline range holds
// the isovalue, and cells composed (their Bernstein range holds it too; ExactMethod's tests in
// that order): the work that the level of detail can take away.
struct CellWork {
  double visited = 0, in_range = 0, composed = 0;
};

struct CellCounter {
  static constexpr int kDegree = 3;
  ExactMethod<3, Composition::kSB2, RootFinder::kLR81> exact;
  mutable long long cells = 0, passed = 0, composed = 0;
  bool cell(const SceneView& s, const int (&c)[3], Vec3<float> o, Vec3<float> d, float ta, float tb, float iso,
            RayHit& out) const {
    ++cells;
    const BSplineCell<3, float> bc = gather_cell<3, float>(s.grid, c[0], c[1], c[2], iso);
    if (may_contain(bc, 0.0f)) {
      ++passed;
      if (may_contain(to_scaled_bernstein(bc), 0.0f)) ++composed;
    }
    return exact.cell(s, c, o, d, ta, tb, iso, out);
  }
};

template <class Scene>
CellWork cells_per_ray(const Scene& scene, const Camera& cam, const Volume& v, float iso) {
  const CameraFrame cf = make_camera_frame(cam);
  CellCounter counter{{RenderSettings{}.roots}};
  long long rays = 0;
  const Vec3<float> o{float((cam.eye.x - v.origin().x) / v.spacing().x), float((cam.eye.y - v.origin().y) / v.spacing().y),
                      float((cam.eye.z - v.origin().z) / v.spacing().z)};
  for (int r = 0; r < cam.height; r += 2)
    for (int c = 0; c < cam.width; c += 2, ++rays) {
      const Vec3<double> dw = cf.direction(r, c);
      const Vec3<float> d{float(dw.x / v.spacing().x), float(dw.y / v.spacing().y), float(dw.z / v.spacing().z)};
      trace_first_hit(scene, o, d, 0.0f, INFINITY, iso, counter);
    }
  return {double(counter.cells) / double(rays), double(counter.passed) / double(rays),
          double(counter.composed) / double(rays)};
}

// The share of the octree walk in tracing, on one thread over every 4th pixel: each ray traced
// (the frame's method), then walked again through the same leaves up to its hit without any
// cell work; best of 3 each. What is left after the walk is the cells' work.
struct Walk {
  double share = 0, leaves = 0; // walk time / trace time; leaves entered per ray
};

Walk walk_share(const LodSceneView* lod, const SceneView* plain, const Camera& cam, const Volume& v, float iso) {
  const CameraFrame cf = make_camera_frame(cam);
  const ExactMethod<3, Composition::kSB2, RootFinder::kLR81> exact{RenderSettings{}.roots};
  const Vec3<float> o{float((cam.eye.x - v.origin().x) / v.spacing().x), float((cam.eye.y - v.origin().y) / v.spacing().y),
                      float((cam.eye.z - v.origin().z) / v.spacing().z)};
  std::vector<Vec3<float>> dirs;
  for (int r = 0; r < cam.height; r += 2)
    for (int c = 0; c < cam.width; c += 2) {
      const Vec3<double> dw = cf.direction(r, c);
      dirs.push_back({float(dw.x / v.spacing().x), float(dw.y / v.spacing().y), float(dw.z / v.spacing().z)});
    }
  std::vector<float> t_hit(dirs.size());
  double trace_ms = 1e300, walk_ms = 1e300;
  long long leaves = 0;
  for (int rep = 0; rep < 3; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const RayHit h = lod ? trace_first_hit(*lod, o, dirs[i], 0.0f, INFINITY, iso, exact)
                           : trace_first_hit(*plain, o, dirs[i], 0.0f, INFINITY, iso, exact);
      t_hit[i] = h.hit ? h.t : INFINITY;
    }
    auto t1 = std::chrono::steady_clock::now();
    leaves = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const SceneView& box = lod ? lod->level[0] : *plain;
      float t_min = 0.0f, t_max = t_hit[i];
      if (!detail::clip_to_box<3>(box, o, dirs[i], t_min, t_max)) continue;
      OctreeWalker walker(box.tree, o, dirs[i], t_min, t_max, iso);
      int leaf[3], depth;
      float enter, exit;
      while (walker.next_leaf(leaf, enter, exit, depth)) ++leaves;
    }
    auto t2 = std::chrono::steady_clock::now();
    trace_ms = std::min(trace_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    walk_ms = std::min(walk_ms, std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  return {walk_ms / trace_ms, double(leaves) / double(dirs.size())};
}

// The camera rotated about the vertical axis through the target by `degrees`.
Camera orbit(const Camera& c, double degrees) {
  const double r = degrees * 3.14159265358979 / 180.0;
  const Vec3<double> o = c.eye - c.target;
  Camera out = c;
  out.eye = c.target + Vec3<double>{o.x * std::cos(r) - o.y * std::sin(r), o.x * std::sin(r) + o.y * std::cos(r), o.z};
  return out;
}

int run(int argc, char** argv) {
  const BenchOptions opt = parse_options(argc, argv, "lod");
  const int W = opt.quick ? 256 : 1024, H = opt.quick ? 192 : 768, reps = opt.quick ? 1 : 3;
  const std::vector<float> eps = opt.quick ? std::vector<float>{0.0f, 0.0125f, 0.05f}
                                           : std::vector<float>{0.0f, 0.00375f, 0.0075f, 0.0125f, 0.025f, 0.05f};
  CpuRenderer renderer(0);
  std::cout << "# Table 4: view-dependent wavelet reconstruction, tri-cubic, " << W << "x" << H << ", "
            << renderer.threads() << " threads\n\ncpu: " << cpu_model() << "\ncompiler: " << compiler_name()
            << "\nflags: " << WAVEISO_BENCH_CXX_FLAGS << "\nload average: " << load_average() << "\n";
  Table paper{"The paper (Dragon 128³, GTX 285)", {"", "full", "6(b)", "6(c)", "6(d)", "6(e)"}, {}};
  {
    std::vector<std::string> r{"reconstruction ms"}, d{"rendering ms"}, m{"MSE ×10³"}, c{"chunks active %"};
    for (int i = 0; i < 5; ++i) {
      r.push_back(fmt(kPaperReconstructMs[i]));
      d.push_back(fmt(kPaperRenderMs[i]));
      m.push_back(fmt(kPaperMse[i]));
      c.push_back(fmt(kPaperChunks[i]));
    }
    paper.rows = {r, d, m, c};
  }
  paper.print();

  Json results = Json::array();
  Table memory{"Hierarchy: levels, preprocessing, memory (bytes per voxel)", {"dataset", "levels", "chunks", "analysis ms", "hierarchy B/voxel", "reconstruction buffers B/voxel", "plain volume + octree B/voxel"}, {}};
  // Quick (CI smoke) run: Bucky and the 128³ volume; full: the 128³ and 256³ ones of Table 3.
  const int columns[] = {opt.quick ? 0 : 1, opt.quick ? 1 : 2};
  for (const int col : columns) {
    const Dataset& ds = kDatasets[col];
    double volume_ms = 0;
    const std::optional<Volume> loaded = load_dataset(ds, opt.data_dir, volume_ms);
    if (!loaded) continue;
    const Volume& v = *loaded;
    const int n[3] = {v.size(0), v.size(1), v.size(2)};
    const int levels = WaveletHierarchy::default_levels(n, WaveletHierarchy::kDefaultChunk);
    const WaveletHierarchy h = WaveletHierarchy::build(v, 3, levels);
    const Octree tree = Octree::build(v.grid(), 3, Octree::kDefaultLeafCells);
    const Camera cam = surface_camera(v, ds.iso, W, H);
    const RenderSettings rs;
    // The plain frame is rendered again right before each multiresolution frame, and a row's
    // ratio is the median over the repetitions of these adjacent pairs: on a shared machine
    // the load moves within seconds, and two best-of times taken apart would not compare.
    double plain_best = 1e300;
    Json jd = Json::object().set("dataset", ds.label).set("iso", ds.iso).set("width", W).set("height", H)
                  .set("levels", levels).set("analysis_ms", h.build_ms());
    SceneView plain_scene{v.grid(), tree.view(), {}};
    for (int a = 0; a < 3; ++a) plain_scene.cells[a] = v.size(a) - 1; // tri-cubic: odd degree
    const CellWork plain_work = cells_per_ray(plain_scene, cam, v, ds.iso);
    const Walk plain_walk = walk_share(nullptr, &plain_scene, cam, v, ds.iso);
    Table t{ds.label + ", iso " + fmt(ds.iso) + ", " + std::to_string(levels) + " levels; plain renderer: " +
                fmt(plain_work.visited) + " cells visited, " + fmt(plain_work.in_range) + " in range, " +
                fmt(plain_work.composed) + " composed per ray, octree walk " + fmt(100.0 * plain_walk.share) + " % of tracing",
            {"ε", "reconstruction ms (scratch)", "reconstruction ms (2° orbit)", "chunks redone (orbit)", "rendering ms", "plain ms (same run)", "rendering / plain", "MSE ×10³", "chunks active %", "pixels at level 0 %", "cells visited / ray", "cells in range / ray", "cells composed / ray", "octree walk % of tracing"}, {}};
    Frame full;
    Json rows = Json::array();
    std::size_t work_bytes = 0;
    for (const float e : eps) {
      double scratch_ms = 1e300, orbit_ms = 1e300, render_ms = 1e300, plain_ms = 1e300;
      std::vector<double> ratios;
      LodStats st, moved;
      Frame f;
      CellWork work;
      Walk walk;
      for (int r = 0; r < reps; ++r) {
        LodReconstruction lod(h, v, LodReconstruction::kDefaultLeafCells);
        moved = lod.update(orbit(cam, -2.0).eye, ds.iso, e, renderer.pool());
        st = lod.update(cam.eye, ds.iso, e, renderer.pool()); // incremental: 2° from the last frame
        orbit_ms = std::min(orbit_ms, st.reconstruct_ms);
        LodReconstruction fresh(h, v, LodReconstruction::kDefaultLeafCells);
        const LodStats s0 = fresh.update(cam.eye, ds.iso, e, renderer.pool());
        scratch_ms = std::min(scratch_ms, s0.reconstruct_ms);
        const double plain_now = renderer.render(v, tree, cam, ds.iso, rs).render_ms;
        f = renderer.render(fresh, cam, ds.iso, rs);
        plain_ms = std::min(plain_ms, plain_now);
        render_ms = std::min(render_ms, f.render_ms);
        ratios.push_back(f.render_ms / plain_now);
        work_bytes = fresh.memory_bytes();
        if (r == 0) {
          const LodSceneView view = fresh.view();
          work = cells_per_ray(view, cam, v, ds.iso);
          walk = walk_share(&view, nullptr, cam, v, ds.iso);
        }
      }
      std::sort(ratios.begin(), ratios.end());
      const double ratio = ratios[ratios.size() / 2];
      if (e == 0.0f) full = f;
      long long level0 = 0, hits = 0;
      for (std::size_t p = 0; p < f.level.size(); ++p)
        if (f.level[p] != kNoLevel) {
          ++hits;
          level0 += f.level[p] == 0;
        }
      const double mse = image_mse(f, full);
      const double active = 100.0 * double(st.chunks_active) / double(std::max<std::int64_t>(st.chunks_total, 1));
      t.rows.push_back({fmt(e), fmt(scratch_ms), fmt(orbit_ms), fmt_int(st.chunks_reconstructed) + " / " + fmt_int(st.chunks_valid),
                        fmt(render_ms), fmt(plain_ms), fmt(ratio), fmt(mse), fmt(active), fmt(hits ? 100.0 * double(level0) / double(hits) : 0.0),
                        fmt(work.visited), fmt(work.in_range), fmt(work.composed), fmt(100.0 * walk.share)});
      plain_best = std::min(plain_best, plain_ms);
      rows.push(Json::object().set("epsilon", e).set("reconstruct_ms_scratch", scratch_ms)
                    .set("reconstruct_ms_orbit", orbit_ms).set("chunks_redone_orbit", st.chunks_reconstructed)
                    .set("chunks_valid", st.chunks_valid).set("render_ms", render_ms).set("plain_render_ms", plain_ms).set("render_over_plain", ratio).set("mse_e3", mse)
                    .set("chunks_active", st.chunks_active).set("chunks_total", st.chunks_total)
                    .set("hits", f.hits).set("level0_pixels", level0).set("cells_per_ray", work.visited)
                    .set("cells_in_range_per_ray", work.in_range).set("cells_composed_per_ray", work.composed).set("walk_share", walk.share).set("leaves_per_ray", walk.leaves));
    }
    t.print();
    const double voxels = double(n[0]) * n[1] * n[2];
    std::int64_t chunks = 0;
    for (int l = 1; l <= levels; ++l) chunks += h.layout(l).chunk_count();
    memory.rows.push_back({ds.label, fmt_int(levels), fmt_int(chunks), fmt(h.build_ms()), fmt(double(h.memory_bytes()) / voxels),
                           fmt(double(work_bytes) / voxels), fmt(double(v.memory_bytes() + tree.memory_bytes()) / voxels)});
    jd.set("plain_render_ms", plain_best).set("plain_cells_per_ray", plain_work.visited)
        .set("plain_cells_in_range_per_ray", plain_work.in_range).set("plain_cells_composed_per_ray", plain_work.composed).set("plain_walk_share", plain_walk.share).set("plain_leaves_per_ray", plain_walk.leaves);
    jd.set("hierarchy_bytes", double(h.memory_bytes())).set("reconstruction_bytes", double(work_bytes))
        .set("voxels", voxels).set("rows", rows);
    results.push(jd);
  }
  memory.print();
  write_json(opt.json_path, Json::object().set("machine", machine_json()).set("threads", renderer.threads()).set("datasets", results));
  std::cout << "\nJSON: " << opt.json_path << "\n";
  return 0;
}

} // namespace
} // namespace waveiso::bench

int main(int argc, char** argv) { return waveiso::bench::run(argc, argv); }
