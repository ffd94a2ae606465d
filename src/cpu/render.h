// The CPU renderer: one ray per pixel over screen tiles on a thread pool.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "../core/octree.h"
#include "../core/volume.h"
#include "lod_reconstruction.h"
#include "thread_pool.h"
#include "waveiso/poly/compose.h"
#include "waveiso/render/camera.h"
#include "waveiso/render/shade.h"
#include "waveiso/roots/first_root.h"

namespace waveiso {

enum class Method { kExact, kSampling };

struct RenderSettings {
  Composition composition = Composition::kSB2;
  RootFinder root_finder = RootFinder::kLR81;
  Method method = Method::kExact;
  // Cell-local accuracy of the first root (tolerance mode): 1e-5 of a cell is below float
  // resolution of the depth for any practical volume.
  RootOptions<float> roots{5, 1e-5f};
  float sampling_step = 0.5f; // sampling method: distance between samples, in voxels
  int sampling_bisections = 10;
  // Exact method of degree 2 or 3: reuse each cell's basis transform across the rays of a tile
  // (transformed_cell_cache.h). Same results either way; the CUDA
  // backend ignores it.
  bool cell_cache = true;
  // Cull each block of cull_block² pixels by one octree walk for its cone of rays, and bound its
  // rays' searches by the leaves found (accel/ray_cone.h). 0 turns it off. A divisor of the
  // CPU's 16-pixel tile; the whole tile measured best, blocks of 4 and 8 cull a few more rays
  // for more cone walks (BENCHMARKS.md, Table 3). Same results either way. The CUDA backend
  // culls per thread block whenever cull_block > 0 (its size is the thread block's).
  int cull_block = 16;
  // CPU, with culling: the rays of a block take their leaves from the list its cone walk made
  // (accel/leaf_list.h) instead of walking the octree each. Same results either way (but for
  // rays through a leaf's edge or corner in a multiresolution frame: leaf_list.h); the CUDA
  // backend ignores it.
  bool leaf_lists = true;
  // CPU, exact method, with leaf lists: trace the rays of a block eight at a time over its list
  // (ray_packet.h), in the blocks whose cells (in a multiresolution frame, those of the finest
  // level the block's leaves hold) span at least packet_min_cell_pixels pixels (0: every block;
  // below about a pixel per cell, a packet's rays share too few cells to pay: ray_packet.h,
  // cell_pixels).
  // Same results either way.
  bool packets = true;
  double packet_min_cell_pixels = 1.25;
  // CPU: run the tile loops' AVX2 twins where the CPU has AVX2 (cpu_isa.h); false runs the
  // portable baseline code. The same frames bit for bit either way; the CUDA backend ignores it.
  bool avx2 = true;
  Material material{};
};

inline constexpr std::uint8_t kNoLevel = 255; // Frame::level of a pixel whose ray missed

struct Frame {
  int width = 0, height = 0;
  std::vector<float> depth;        // H×W, world units from the eye, +inf on miss
  std::vector<float> normal;       // H×W×3, world-space unit normals (0 on miss)
  std::vector<std::uint8_t> rgba;  // H×W×4
  std::vector<std::uint8_t> level; // H×W, wavelet level of the hit cells (kNoLevel on miss)
  double render_ms = 0;
  std::int64_t rays = 0, hits = 0;
  const char* cpu_isa = ""; // CpuRenderer's frames: the tile loop's instruction set (cpu_isa.h)
};

inline constexpr int kMaxImageSide = 16384; // pixels per image side, on every backend

// A frame of width × height pixels with its buffers allocated (every renderer's first step).
Frame make_frame(int width, int height);

// std::invalid_argument for a degenerate camera (camera_problem) or an image larger than
// kMaxImageSide per side: the camera checks of every renderer, volumes' and surfaces'.
void check_camera(const Camera& camera);

// The checks every backend makes before rendering: std::invalid_argument for a degenerate camera,
// an image too large, a non-finite isovalue, a bad sampling step, a cull block that does not
// divide the tile, or an octree degree outside 1..3.
void check_render_inputs(const Camera& camera, float iso, const RenderSettings& settings, int degree);

// The sampling method's step along t: settings.sampling_step voxels of the smallest spacing.
float sampling_step_t(const RenderSettings& settings, Vec3<double> spacing);

// The sampling method's samples lie at k·h along each ray (h = sampling_step_t), counted from the
// eye in 64 bits: std::invalid_argument where h is no normal float (a spacing beyond float's
// range), or the box of n samples at origin reaches 2^62 steps from the eye. Other methods: none.
void check_sampling_grid(const RenderSettings& settings, const Camera& camera, Vec3<double> origin,
                         Vec3<double> spacing, const int (&n)[3]);

// Renders `volume` with the octree `tree` (built for the degree wanted). Throws
// std::invalid_argument for bad inputs (check_render_inputs, check_sampling_grid) and an octree
// built for another volume (Octree::check_fits).
class CpuRenderer {
 public:
  explicit CpuRenderer(int threads = 0);
  int threads() const { return pool_->size(); }
  Frame render(const Volume& volume, const Octree& tree, const Camera& camera, float iso,
               const RenderSettings& settings);
  // The mixed-level field of `lod` as its last update() left it (same camera and iso expected).
  Frame render(const LodReconstruction& lod, const Camera& camera, float iso,
               const RenderSettings& settings);
  ThreadPool& pool() { return *pool_; }

 private:
  Frame render_scene(const SceneView* scene, const LodSceneView* lod, const Volume& volume,
                     int degree, const Camera& camera, float iso, const RenderSettings& settings);

  std::unique_ptr<ThreadPool> pool_;
};

} // namespace waveiso
