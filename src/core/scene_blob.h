// The scene of one render (coefficient grid + min/max octree of one degree) as one pointer-free
// byte blob (STYLE B4.6): what the CUDA backend uploads as is, in a single copy.
//
// Sections are addressed by byte offsets from the blob's start, each aligned to kBlobAlign bytes:
//
//   0            grid_offset                              nodes_offset               bytes
//   | header     | coefficient grid: float, padded,        | octree nodes: MinMax,    |
//   |            | x fastest (scene/grid.h)                | level by level           |
//
// A copy of the blob anywhere (host or device memory) is read through scene_view_at(layout,
// base): the same SceneView the CPU renderer builds from Volume and Octree, with its two pointers
// rebased onto that copy. (The wavelet hierarchy is a blob of its own: hierarchy_blob.h.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "blob_bounds.h"
#include "octree.h"
#include "volume.h"
#include "waveiso/render/trace.h"

namespace waveiso {

inline constexpr std::uint32_t kSceneBlobMagic = 0x4f534957; // "WISO", little-endian
inline constexpr std::uint32_t kSceneBlobVersion = 2; // 2: octree levels store only the nodes over the cells

struct SceneBlobHeader {
  std::uint32_t magic = kSceneBlobMagic;
  std::uint32_t version = kSceneBlobVersion;
  std::int32_t degree = 0;
  std::int32_t n[3] = {0, 0, 0};     // samples per axis, unpadded
  std::int32_t cells[3] = {0, 0, 0}; // cell_count<degree>(n) per axis
  std::int32_t levels = 0, leaf_cells = 0;                // the octree's layout: lay_out_octree of the cells
  std::int64_t stride_y = 0, stride_z = 0;                // of the padded grid, in floats
  std::uint64_t grid_offset = 0, grid_bytes = 0;          // coefficient section
  std::uint64_t nodes_offset = 0, nodes_bytes = 0;        // octree section
  std::uint64_t bytes = 0;                                // the whole blob
};
static_assert(std::is_trivially_copyable_v<SceneBlobHeader>);
static_assert(sizeof(SceneBlobHeader) <= kBlobAlign);

// Layout of the blob of (volume, tree). std::invalid_argument when the octree does not cover the
// volume's cells (built for another volume).
SceneBlobHeader scene_blob_layout(const Volume& volume, const Octree& tree);

// Writes the blob described by `layout` (from scene_blob_layout of the same volume and tree) to
// dst, which holds layout.bytes bytes.
void pack_scene_blob(const Volume& volume, const Octree& tree, const SceneBlobHeader& layout,
                     std::byte* dst);

// Why `bytes` (size bytes) is not a well-formed scene blob, or nullptr: magic, version, section
// alignment and bounds, and the octree's node count.
const char* scene_blob_problem(const std::byte* bytes, std::size_t size);

// The scene read from a copy of the blob at `base` (host or device address).
SceneView scene_view_at(const SceneBlobHeader& layout, const void* base);

// The blob in host memory (tests, and whoever packs without a staging buffer of its own).
std::vector<std::byte> make_scene_blob(const Volume& volume, const Octree& tree);

} // namespace waveiso
