// The per-tile work of the CPU renderer, templated on everything chosen at run time (degree,
// composition, root finder, method, single- or multiresolution scene) so that the hot loop has
// no branch on them. Instantiated per degree in render_d{1,2,3}.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "cpu_isa.h"
#include "ray_packet.h"
#include "render.h"
#include "transformed_cell_cache.h"
#include "waveiso/accel/leaf_list.h"
#include "waveiso/accel/ray_cone.h"
#include "waveiso/render/pixel.h"
#include "waveiso/render/trace_lod.h"

namespace waveiso::cpu {

inline constexpr int kTile = 16; // pixels per tile side

struct TileJob {
  const SceneView* scene;   // a single-resolution frame, or
  const LodSceneView* lod;  // a multiresolution one (the other is null)
  const CameraFrame* camera;
  Vec3<double> origin, inv_spacing;
  float iso;
  const RenderSettings* settings;
  Frame* frame;
  int tiles_x;
};

using TileFn = std::int64_t (*)(const TileJob&, int tile); // returns the tile's hit count

// Stores pixel (r, c) of the frame (render/pixel.h computes it, as the CUDA kernel does) and
// the wavelet level of its hit.
inline void write_pixel(const TileJob& job, int r, int c, const PixelValue& p, const RayHit& h) {
  Frame& f = *job.frame;
  const std::int64_t px = std::int64_t(r) * f.width + c;
  f.depth[px] = p.depth;
  for (int k = 0; k < 3; ++k) f.normal[3 * px + k] = p.normal[k];
  for (int k = 0; k < 4; ++k) f.rgba[4 * px + k] = p.rgba[k];
  f.level[px] = h.hit ? std::uint8_t(h.level) : kNoLevel;
}

// Whether a frame's blocks with leaf lists trace packets (RenderSettings::packets).
inline bool traces_packets(const RenderSettings& s) {
#ifdef WAVEISO_HAVE_RAY_PACKETS
  return s.packets;
#else
  (void)s;
  return false;
#endif
}

// One block of a tile as its culling left it: pixels [r0, r1) × [c0, c1), whose rays can hit
// only for t in [t_start, t_end], with the block's leaf list (null where it has none).
struct Block {
  int r0, r1, c0, c1;
  float t_start, t_end;
  const LeafList* leaves;
};

// What a block tracer takes: the block, its rays, the scene and the method. One argument, so
// that each tracer has an AVX2 twin (avx2_twin below).
template <class Scene, class Method>
struct BlockTrace {
  const TileJob* job;
  const PixelRays* rays;
  const Scene* scene;
  const Method* method;
  Block block;
  double ndc_x[kTile]; // each column's part of its pixels' world directions, computed once

  // The unit world direction of the block's pixel in column c of the row at ndc_y.
  Vec3<double> direction(int c, double ndc_y) const {
    return normalize(rays->camera.through(ndc_x[c - block.c0], ndc_y));
  }
  // Stores pixel (r, c) from its ray's hit and world direction; 1 for a hit, else 0.
  int store(int r, int c, const RayHit& h, Vec3<double> dw) const {
    write_pixel(*job, r, c, pixel_value(h, dw, job->inv_spacing, job->settings->material), h);
    return h.hit ? 1 : 0;
  }
};

// The block's rays traced one by one. Returns the block's hit count.
template <class Scene, class Method>
std::int64_t trace_rays_alone(const BlockTrace<Scene, Method>& t) {
  const Block& b = t.block;
  std::int64_t hits = 0;
  for (int r = b.r0; r < b.r1; ++r) {
    const double ndc_y = t.rays->camera.ndc_y(r);
    for (int c = b.c0; c < b.c1; ++c) {
      const Vec3<double> dw = t.direction(c, ndc_y);
      const RayHit h = trace_first_hit(*t.scene, t.rays->eye, t.rays->cell_direction(dw), b.t_start, b.t_end,
                                       t.job->iso, *t.method, b.leaves);
      hits += t.store(r, c, h, dw);
    }
  }
  return hits;
}

#ifdef WAVEISO_HAVE_RAY_PACKETS
// The block's rays traced in packets of a row's kPacketLanes pixels over its (complete) leaf
// list. Returns the block's hit count.
template <class Scene, class Method>
std::int64_t trace_rays_in_packets(const BlockTrace<Scene, Method>& t) {
  const Block& b = t.block;
  RayPacket packet;
  packet.o = t.rays->eye;
  Vec3<double> dw[kPacketLanes];
  std::int64_t hits = 0;
  for (int r = b.r0; r < b.r1; ++r) {
    const double ndc_y = t.rays->camera.ndc_y(r);
    for (int p0 = b.c0; p0 < b.c1; p0 += kPacketLanes) {
      packet.lanes = std::min(kPacketLanes, b.c1 - p0);
      for (int l = 0; l < packet.lanes; ++l) {
        dw[l] = t.direction(p0 + l, ndc_y);
        packet.d[l] = t.rays->cell_direction(dw[l]);
      }
      trace_packet(*t.scene, *b.leaves, b.t_start, b.t_end, t.job->iso, *t.method, packet);
      for (int l = 0; l < packet.lanes; ++l) hits += t.store(r, p0 + l, packet.hit[l], dw[l]);
    }
  }
  return hits;
}
#endif

#ifdef WAVEISO_HAVE_AVX2_TWINS
// Tracer with everything it calls inlined, compiled for AVX2 (cpu_isa.h says why so). One twin
// per block tracer, not per tile loop: GCC's dataflow passes grow faster than linearly with a
// function's size, and one flattened loop holding all four tracers (cached or not, alone or
// in packets) took 414 s of the tri-cubic unit's compile time, its cached half alone 163 s.
template <auto Tracer, class Trace>
[[gnu::target("avx2"), gnu::flatten]] std::int64_t avx2_twin(const Trace& t) {
  return Tracer(t);
}
#endif

// Tracer(t), in its AVX2 twin where Isa asks for it.
template <CpuIsa Isa, auto Tracer, class Trace>
std::int64_t trace_block(const Trace& t) {
#ifdef WAVEISO_HAVE_AVX2_TWINS
  if constexpr (Isa == CpuIsa::kAvx2) return avx2_twin<Tracer>(t);
#endif
  return Tracer(t);
}

// The tile's pixels, block by block: each block culled (where the settings cull), then traced
// by one of the block tracers. Culling stays in the baseline code: it runs once per block.
template <int D, CpuIsa Isa, class Scene, class Method>
std::int64_t render_tile(const TileJob& job, int tile, const Scene& scene, const Method& method) {
  const int tx = tile % job.tiles_x, ty = tile / job.tiles_x;
  const Frame& f = *job.frame;
  const PixelRays rays = make_pixel_rays<D>(*job.camera, job.origin, job.inv_spacing);
  const int r_end = std::min((ty + 1) * kTile, f.height), c_end = std::min((tx + 1) * kTile, f.width);
  // blocks of pixels culled together (accel/ray_cone.h): smaller ones cull more rays, for more
  // cone walks; without culling, the tile is one block
  const int block = job.settings->cull_block > 0 ? job.settings->cull_block : kTile;
  // a block's cone walk may list its leaves for the rays (accel/leaf_list.h)
  const bool list_leaves = job.settings->leaf_lists && job.settings->cull_block > 0;
  LeafList leaves;
  std::int64_t hits = 0;
  for (int r0 = ty * kTile; r0 < r_end; r0 += block) {
    const int r1 = std::min(r0 + block, r_end);
    for (int c0 = tx * kTile; c0 < c_end; c0 += block) {
      const int c1 = std::min(c0 + block, c_end);
      BlockTrace<Scene, Method> t{&job, &rays, &scene, &method,
                                  {r0, r1, c0, c1, 0.0f, std::numeric_limits<float>::infinity(),
                                   list_leaves ? &leaves : nullptr},
                                  {}};
      if (job.settings->cull_block > 0) {
        const OctreeView& tree = octree_of(scene);
        const BlockSpan span =
            list_leaves ? block_leaves(tree, *job.camera, rays.eye, job.inv_spacing, job.iso, r0, r1, c0, c1, leaves)
                        : block_span(tree, *job.camera, rays.eye, job.inv_spacing, job.iso, r0, r1, c0, c1);
        if (!span.any()) { // no ray of the block can hit: misses, untraced
          for (int r = r0; r < r1; ++r)
            for (int c = c0; c < c1; ++c) write_pixel(job, r, c, pixel_value(RayHit{}, {}, {}, {}), RayHit{});
          continue;
        }
        t.block.t_start = span.t_start;
        t.block.t_end = span.t_end;
      }
      for (int c = c0; c < c1; ++c) t.ndc_x[c - c0] = rays.camera.ndc_x(c);
#ifdef WAVEISO_HAVE_RAY_PACKETS
      if constexpr (kPacketMethod<Method>) { // cells of the block's finest level on screen
        if (list_leaves && leaves.complete && traces_packets(*job.settings) &&
            std::ldexp(cell_pixels(*job.camera, job.inv_spacing, t.block.t_start), finest_level(scene, leaves)) >=
                job.settings->packet_min_cell_pixels) {
          hits += trace_block<Isa, &trace_rays_in_packets<Scene, Method>>(t);
          continue;
        }
      }
#endif
      hits += trace_block<Isa, &trace_rays_alone<Scene, Method>>(t);
    }
  }
  return hits;
}

// The frame's scene, single- or multiresolution (Lod), as the tile's tracer takes it.
template <int D, bool Lod, CpuIsa Isa, class Method>
std::int64_t render_tile(const TileJob& job, int tile, const Method& method) {
  if constexpr (Lod)
    return render_tile<D, Isa>(job, tile, *job.lod, method);
  else
    return render_tile<D, Isa>(job, tile, *job.scene, method);
}

// The exact method; for degrees 2 and 3, with the tile's transformed-cell cache unless the
// settings turn it off. A tri-linear cell's transform is the identity, so there the cache would
// save only the gather: 0.96–1.03 of the uncached frame time (BENCHMARKS.md, Table 3).
template <int D, bool Lod, Composition C, RootFinder F, CpuIsa Isa>
std::int64_t exact_tile(const TileJob& job, int tile) {
  const ExactMethod<D, C, F> exact{job.settings->roots};
  if constexpr (D >= 2) {
    if (job.settings->cell_cache) {
      TransformedCellCache<C, D> cache; // one tile: one isovalue
      return render_tile<D, Lod, Isa>(job, tile, CachedExactMethod<D, C, F>{exact, &cache});
    }
  }
  return render_tile<D, Lod, Isa>(job, tile, exact);
}

template <int D, bool Lod, CpuIsa Isa>
std::int64_t sampling_tile(const TileJob& job, int tile) {
  const Vec3<double> spacing{1.0 / job.inv_spacing.x, 1.0 / job.inv_spacing.y, 1.0 / job.inv_spacing.z};
  const SamplingMethod<D> m{sampling_step_t(*job.settings, spacing), job.settings->sampling_bisections};
  return render_tile<D, Lod, Isa>(job, tile, m);
}

// The tile loop a frame runs, and the instruction set it was compiled for.
struct TileLoop {
  TileFn fn = nullptr;
  CpuIsa isa = CpuIsa::kBaseline;
};

// The loop of degree D for these choices, its AVX2 twin where isa is kAvx2 and it has one.
template <int D>
TileLoop select_tile_fn(Composition c, RootFinder f, Method m, bool lod, CpuIsa isa);

} // namespace waveiso::cpu
