#include "hierarchy_blob.h"

#include <cstdint>
#include <cstring>

#include "blob_bounds.h"

namespace waveiso {

namespace {

using blob::aligned;
using blob::inside;
using blob::product;

std::uint64_t coarsest_bytes_of(const LevelLayout& lay) {
  return product(
      {std::uint64_t(lay.nodes(0)), std::uint64_t(lay.nodes(1)), std::uint64_t(lay.nodes(2)), sizeof(float)});
}

std::uint64_t details_bytes_of(const LevelLayout& lay, int k) {
  const std::uint64_t cube = std::uint64_t(k) * k * k;
  return product({std::uint64_t(lay.chunks[0]), std::uint64_t(lay.chunks[1]), std::uint64_t(lay.chunks[2]), cube,
                  WaveletHierarchy::kDetailBands * sizeof(float)});
}

} // namespace

HierarchyBlobHeader hierarchy_blob_layout(const WaveletHierarchy& h) {
  HierarchyBlobHeader b;
  b.degree = h.degree();
  b.levels = h.levels();
  b.chunk = h.chunk();
  for (int l = 0; l <= h.levels(); ++l) b.layout[l] = h.layout(l);
  b.coarsest_offset = aligned(sizeof(HierarchyBlobHeader));
  b.coarsest_bytes = coarsest_bytes_of(h.layout(h.levels()));
  std::uint64_t end = b.coarsest_offset + b.coarsest_bytes;
  for (int l = 1; l <= h.levels(); ++l) {
    b.details_offset[l] = aligned(end);
    b.details_bytes[l] = details_bytes_of(h.layout(l), h.chunk());
    end = b.details_offset[l] + b.details_bytes[l];
  }
  b.bytes = aligned(end);
  return b;
}

std::vector<HierarchyBlobSection> hierarchy_blob_sections(const WaveletHierarchy& h,
                                                          const HierarchyBlobHeader& layout) {
  std::vector<HierarchyBlobSection> s{{layout.coarsest_offset, layout.coarsest_bytes, h.coarsest().data()}};
  for (int l = 1; l <= layout.levels; ++l)
    s.push_back({layout.details_offset[l], layout.details_bytes[l], h.details(l, 0)});
  return s;
}

void pack_hierarchy_blob(const WaveletHierarchy& h, const HierarchyBlobHeader& layout, std::byte* dst) {
  std::memset(dst, 0, layout.bytes); // the padding too: no stray bytes in the blob
  std::memcpy(dst, &layout, sizeof layout);
  for (const HierarchyBlobSection& s : hierarchy_blob_sections(h, layout))
    std::memcpy(dst + s.offset, s.source, s.bytes);
}

const char* hierarchy_blob_problem(const std::byte* bytes, std::size_t size) {
  if (size < sizeof(HierarchyBlobHeader)) return "hierarchy blob shorter than its header";
  HierarchyBlobHeader h;
  std::memcpy(&h, bytes, sizeof h);
  if (h.magic != kHierarchyBlobMagic) return "not a hierarchy blob (wrong magic number)";
  if (h.version != kHierarchyBlobVersion) return "hierarchy blob of another version";
  if (h.bytes != size) return "hierarchy blob size differs from its header";
  if (h.degree < 1 || h.degree > 3) return "hierarchy blob degree outside 1..3";
  if (h.levels < 0 || h.levels > kMaxWaveletLevels) return "hierarchy blob level count out of range";
  if (!WaveletHierarchy::chunk_size_ok(h.chunk))
    return "hierarchy blob chunk size out of range";
  for (int l = 0; l <= h.levels; ++l)
    for (int a = 0; a < 3; ++a) {
      const LevelLayout& lay = h.layout[l];
      if (lay.hi[a] < 0 || lay.hi[a] > (1 << 24) || lay.chunks[a] != wavelet::chunk_of(lay.hi[a], h.chunk) + 1 ||
          lay.cells[a] < 1)
        return "hierarchy blob level layout inconsistent";
    }
  if (h.coarsest_bytes != coarsest_bytes_of(h.layout[h.levels]))
    return "hierarchy blob coarsest level size inconsistent with its layout";
  if (h.coarsest_offset % kBlobAlign) return "hierarchy blob section not aligned";
  if (h.coarsest_offset < sizeof h) return "hierarchy blob sections overlap";
  if (!inside(h.coarsest_offset, h.coarsest_bytes, h.bytes)) return "hierarchy blob sections overrun it";
  std::uint64_t end = h.coarsest_offset + h.coarsest_bytes;
  for (int l = 1; l <= h.levels; ++l) {
    if (h.details_bytes[l] != details_bytes_of(h.layout[l], h.chunk))
      return "hierarchy blob details size inconsistent with its layout";
    if (h.details_offset[l] % kBlobAlign) return "hierarchy blob section not aligned";
    if (h.details_offset[l] < end) return "hierarchy blob sections overlap";
    if (!inside(h.details_offset[l], h.details_bytes[l], h.bytes)) return "hierarchy blob sections overrun it";
    end = h.details_offset[l] + h.details_bytes[l];
  }
  return nullptr;
}

HierarchyBlobView hierarchy_view_at(const HierarchyBlobHeader& h, const void* base) {
  const auto* b = static_cast<const std::byte*>(base);
  HierarchyBlobView v;
  v.coarsest = reinterpret_cast<const float*>(b + h.coarsest_offset);
  for (int l = 1; l <= h.levels; ++l) v.details[l] = reinterpret_cast<const float*>(b + h.details_offset[l]);
  return v;
}

std::vector<std::byte> make_hierarchy_blob(const WaveletHierarchy& h) {
  const HierarchyBlobHeader layout = hierarchy_blob_layout(h);
  std::vector<std::byte> blob(layout.bytes);
  pack_hierarchy_blob(h, layout, blob.data());
  return blob;
}

} // namespace waveiso
