#include "scene_blob.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace waveiso {

using blob::aligned;

SceneBlobHeader scene_blob_layout(const Volume& volume, const Octree& tree) {
  SceneBlobHeader h;
  const CoefficientGrid g = volume.grid();
  const OctreeView t = tree.view();
  tree.check_fits(g.n);
  h.degree = tree.degree();
  for (int a = 0; a < 3; ++a) {
    h.n[a] = g.n[a];
    h.cells[a] = cell_count(h.degree, g.n[a]);
  }
  h.levels = t.levels;
  h.leaf_cells = t.leaf_cells;
  h.stride_y = g.stride_y;
  h.stride_z = g.stride_z;
  h.grid_offset = aligned(sizeof(SceneBlobHeader));
  h.grid_bytes = volume.memory_bytes();
  h.nodes_offset = aligned(h.grid_offset + h.grid_bytes);
  h.nodes_bytes = tree.memory_bytes();
  h.bytes = aligned(h.nodes_offset + h.nodes_bytes);
  return h;
}

void pack_scene_blob(const Volume& volume, const Octree& tree, const SceneBlobHeader& layout,
                     std::byte* dst) {
  std::memset(dst, 0, layout.grid_offset); // header and its padding: no stray bytes in the blob
  std::memcpy(dst, &layout, sizeof layout);
  std::memcpy(dst + layout.grid_offset, volume.grid().data, layout.grid_bytes);
  std::memset(dst + layout.grid_offset + layout.grid_bytes, 0,
              layout.nodes_offset - layout.grid_offset - layout.grid_bytes);
  std::memcpy(dst + layout.nodes_offset, tree.view().nodes, layout.nodes_bytes);
  std::memset(dst + layout.nodes_offset + layout.nodes_bytes, 0,
              layout.bytes - layout.nodes_offset - layout.nodes_bytes);
}

const char* scene_blob_problem(const std::byte* bytes, std::size_t size) {
  if (size < sizeof(SceneBlobHeader)) return "scene blob shorter than its header";
  SceneBlobHeader h;
  std::memcpy(&h, bytes, sizeof h);
  if (h.magic != kSceneBlobMagic) return "not a scene blob (wrong magic number)";
  if (h.version != kSceneBlobVersion) return "scene blob of another version";
  if (h.bytes != size) return "scene blob size differs from its header";
  if (h.degree < 1 || h.degree > 3) return "scene blob degree outside 1..3";
  if (h.levels < 1 || h.levels > kMaxOctreeLevels || h.leaf_cells < 1 || h.leaf_cells > kMaxLeafCells)
    return "scene blob octree levels or leaf size out of range";
  std::uint64_t padded[3];
  for (int a = 0; a < 3; ++a) {
    if (h.n[a] < 2 || h.cells[a] != cell_count(h.degree, h.n[a]))
      return "scene blob sizes inconsistent with its degree";
    padded[a] = std::uint64_t(h.n[a]) + 2 * kGridPad;
  }
  if (std::uint64_t(h.stride_y) != padded[0] || std::uint64_t(h.stride_z) != blob::product({padded[0], padded[1]}) ||
      h.grid_bytes != blob::product({padded[0], padded[1], padded[2], sizeof(float)}))
    return "scene blob grid strides inconsistent with its sizes";
  if (h.levels < octree_levels_for(h.cells, h.leaf_cells)) return "scene blob octree does not cover its cells";
  OctreeView tree;
  if (h.nodes_bytes != std::uint64_t(lay_out_octree(tree, h.cells, h.leaf_cells, h.levels)) * sizeof(MinMax))
    return "scene blob node count inconsistent";
  if (h.grid_offset % kBlobAlign || h.nodes_offset % kBlobAlign) return "scene blob section not aligned";
  if (h.grid_offset < sizeof h || !blob::inside(h.grid_offset, h.grid_bytes, h.bytes) ||
      h.nodes_offset < h.grid_offset + h.grid_bytes || !blob::inside(h.nodes_offset, h.nodes_bytes, h.bytes))
    return "scene blob sections overlap or overrun it";
  return nullptr;
}

SceneView scene_view_at(const SceneBlobHeader& h, const void* base) {
  const auto* b = static_cast<const std::byte*>(base);
  SceneView s;
  s.grid.data = reinterpret_cast<const float*>(b + h.grid_offset);
  for (int a = 0; a < 3; ++a) {
    s.grid.n[a] = h.n[a];
    s.cells[a] = h.cells[a];
  }
  s.grid.stride_y = h.stride_y;
  s.grid.stride_z = h.stride_z;
  lay_out_octree(s.tree, h.cells, h.leaf_cells, h.levels);
  s.tree.nodes = reinterpret_cast<const MinMax*>(b + h.nodes_offset);
  return s;
}

std::vector<std::byte> make_scene_blob(const Volume& volume, const Octree& tree) {
  const SceneBlobHeader layout = scene_blob_layout(volume, tree);
  std::vector<std::byte> blob(layout.bytes);
  pack_scene_blob(volume, tree, layout, blob.data());
  return blob;
}

} // namespace waveiso
