// The wavelet hierarchy (wavelet_hierarchy.h) as one pointer-free byte blob, as the scene blob
// (scene_blob.h) is for a single-resolution scene: what the CUDA backend uploads as is, in one
// copy, for its reconstruction kernels (src/cuda/cuda_lod.cu).
//
//   0            coarsest_offset           details_offset[1]       details_offset[L]      bytes
//   | header     | coarsest level: float,  | level 1's details:     | ...  level L's        |
//   |            | dense, x fastest        | chunk by chunk         |      details          |
//
// Sections start on kBlobAlign bytes. Only what never changes is in it; the levels that
// reconstruction writes, the chunks' activation flags and the traversal octree change per frame
// and live beside it. The activation ranges stay on the host, which plans the reconstruction.
// A blob of its own rather than sections of the scene blob: a multiresolution frame reads none
// of the scene blob's grid or octree (its levels, level 0 included, are reconstructed from this),
// and a single-resolution scene has no hierarchy to pay for.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "scene_blob.h"
#include "wavelet_hierarchy.h"

namespace waveiso {

inline constexpr std::uint32_t kHierarchyBlobMagic = 0x49485357; // "WSHI", little-endian
inline constexpr std::uint32_t kHierarchyBlobVersion = 1;

struct HierarchyBlobHeader {
  std::uint32_t magic = kHierarchyBlobMagic;
  std::uint32_t version = kHierarchyBlobVersion;
  std::int32_t degree = 0, levels = 0, chunk = 0;
  LevelLayout layout[kMaxWaveletLevels + 1] = {};
  std::uint64_t coarsest_offset = 0, coarsest_bytes = 0;
  std::uint64_t details_offset[kMaxWaveletLevels + 1] = {}; // level 0 has none: 0
  std::uint64_t details_bytes[kMaxWaveletLevels + 1] = {};
  std::uint64_t bytes = 0; // the whole blob
};
static_assert(std::is_trivially_copyable_v<HierarchyBlobHeader>);

// The hierarchy read from a copy of the blob: level L's coefficients and level l's details
// (l = 1..L), laid out as WaveletHierarchy::coarsest() and details(l, 0).
struct HierarchyBlobView {
  const float* coarsest = nullptr;
  const float* details[kMaxWaveletLevels + 1] = {};
};

HierarchyBlobHeader hierarchy_blob_layout(const WaveletHierarchy& h);

// Writes the blob described by `layout` (hierarchy_blob_layout of the same hierarchy) to dst,
// which holds layout.bytes bytes.
void pack_hierarchy_blob(const WaveletHierarchy& h, const HierarchyBlobHeader& layout, std::byte* dst);

// Where each section of `layout` comes from in `h` (the header itself excluded), for copying the
// blob straight into device memory without a host copy of it.
struct HierarchyBlobSection {
  std::uint64_t offset, bytes;
  const void* source;
};
std::vector<HierarchyBlobSection> hierarchy_blob_sections(const WaveletHierarchy& h,
                                                          const HierarchyBlobHeader& layout);

// Why `bytes` (size bytes) is not a well-formed hierarchy blob, or nullptr: magic, version,
// degree, levels, chunk size, each level's layout on its own (not that level l + 1 is level l
// coarsened: the blob is packed from a WaveletHierarchy, which builds them so), section sizes
// against the layouts, alignment and bounds.
const char* hierarchy_blob_problem(const std::byte* bytes, std::size_t size);

// The hierarchy read from a copy of the blob at `base` (host or device address).
HierarchyBlobView hierarchy_view_at(const HierarchyBlobHeader& layout, const void* base);

std::vector<std::byte> make_hierarchy_blob(const WaveletHierarchy& h);

} // namespace waveiso
