// The scene blob (src/core/scene_blob.h) that the CUDA backend uploads: its layout, its
// validation, and that a relocated copy, read through scene_view_at, traces exactly the rays
// that Volume and Octree trace on the CPU.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <limits>
#include <vector>

#include "../../src/core/scene_blob.h"
#include "waveiso/render/pixel.h"

namespace waveiso {
namespace {

Volume blob_volume() { // a non-cubic volume, so that a swapped stride or axis would show
  const int nx = 23, ny = 17, nz = 12;
  std::vector<float> f(std::size_t(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        f[(std::size_t(k) * ny + j) * nx + i] =
            float((i - 11.2) * (i - 11.2) + 1.7 * (j - 8.1) * (j - 8.1) + 2.3 * (k - 5.6) * (k - 5.6));
  return Volume::from_samples(f.data(), nx, ny, nz, {0.9, 1.1, 1.4}, {2.0, -1.0, 0.5});
}

template <int D>
void expect_same_rays(const Volume& v, const Octree& tree, const SceneView& blob_view) {
  SceneView direct;
  direct.grid = v.grid();
  direct.tree = tree.view();
  for (int a = 0; a < 3; ++a) direct.cells[a] = cell_count<D>(v.size(a));
  const Camera cam{{40, -25, 30}, {12, 8, 8}, {0, 0, 1}, 20.0, 40, 30};
  const Vec3<double> inv{1 / v.spacing().x, 1 / v.spacing().y, 1 / v.spacing().z};
  const PixelRays rays = make_pixel_rays<D>(make_camera_frame(cam), v.origin(), inv);
  const ExactMethod<D, Composition::kSB2, RootFinder::kLR81> method{{5, 1e-5f}};
  const float iso = 60.0f, inf = std::numeric_limits<float>::infinity();
  int hits = 0;
  for (int r = 0; r < cam.height; ++r)
    for (int c = 0; c < cam.width; ++c) {
      const Vec3<float> d = rays.cell_direction(rays.world_direction(r, c));
      const RayHit a = trace_first_hit(direct, rays.eye, d, 0.0f, inf, iso, method);
      const RayHit b = trace_first_hit(blob_view, rays.eye, d, 0.0f, inf, iso, method);
      ASSERT_EQ(a.hit, b.hit) << "pixel " << r << ", " << c;
      if (!a.hit) continue;
      ++hits;
      EXPECT_EQ(a.t, b.t);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a.gradient[k], b.gradient[k]);
    }
  EXPECT_GT(hits, 400) << "degree " << D;
}

TEST(SceneBlob, LayoutAndContents) {
  const Volume v = blob_volume();
  const Octree tree = Octree::build(v.grid(), 3, 4);
  const std::vector<std::byte> blob = make_scene_blob(v, tree);
  const SceneBlobHeader h = scene_blob_layout(v, tree);
  EXPECT_EQ(scene_blob_problem(blob.data(), blob.size()), nullptr);
  EXPECT_EQ(blob.size(), h.bytes);
  EXPECT_EQ(h.grid_offset % kBlobAlign, 0u);
  EXPECT_EQ(h.nodes_offset % kBlobAlign, 0u);
  EXPECT_EQ(h.bytes % kBlobAlign, 0u);
  EXPECT_EQ(h.n[0], 23);
  EXPECT_EQ(h.n[2], 12);
  EXPECT_EQ(h.cells[0], 22); // odd degree: n - 1 cells
  EXPECT_EQ(std::memcmp(blob.data() + h.grid_offset, v.grid().data, v.memory_bytes()), 0);
  EXPECT_EQ(std::memcmp(blob.data() + h.nodes_offset, tree.view().nodes, tree.memory_bytes()), 0);
  SceneBlobHeader stored;
  std::memcpy(&stored, blob.data(), sizeof stored);
  EXPECT_EQ(std::memcmp(&stored, &h, sizeof h), 0) << "the blob describes itself";
}

TEST(SceneBlob, ARelocatedCopyTracesLikeTheVolumeAndOctree) {
  const Volume v = blob_volume();
  for (int degree = 1; degree <= 3; ++degree) {
    const Octree tree = Octree::build(v.grid(), degree, 4);
    const std::vector<std::byte> blob = make_scene_blob(v, tree);
    // Another address, as on the device: only the base changes.
    std::vector<std::byte> copy(blob.size() + kBlobAlign);
    std::byte* base = copy.data() + (kBlobAlign - reinterpret_cast<std::uintptr_t>(copy.data()) % kBlobAlign);
    std::memcpy(base, blob.data(), blob.size());
    const SceneView view = scene_view_at(scene_blob_layout(v, tree), base);
    switch (degree) {
      case 1: expect_same_rays<1>(v, tree, view); break;
      case 2: expect_same_rays<2>(v, tree, view); break;
      default: expect_same_rays<3>(v, tree, view); break;
    }
  }
}

TEST(SceneBlob, DamageIsDetected) {
  const Volume v = blob_volume();
  const Octree tree = Octree::build(v.grid(), 2, 4);
  const std::vector<std::byte> good = make_scene_blob(v, tree);
  const auto damaged = [&](auto&& change) {
    std::vector<std::byte> b = good;
    SceneBlobHeader h;
    std::memcpy(&h, b.data(), sizeof h);
    change(h);
    std::memcpy(b.data(), &h, sizeof h);
    const char* p = scene_blob_problem(b.data(), b.size());
    return std::string(p ? p : "(none)");
  };
  EXPECT_EQ(std::string(scene_blob_problem(good.data(), 10)), "scene blob shorter than its header");
  EXPECT_EQ(std::string(scene_blob_problem(good.data(), good.size() - kBlobAlign)),
            "scene blob size differs from its header");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.magic ^= 1; }), "not a scene blob (wrong magic number)");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.version = 99; }), "scene blob of another version");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.cells[1] += 1; }), "scene blob sizes inconsistent with its degree");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.stride_y += 1; }), "scene blob grid strides inconsistent with its sizes");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.levels += 1; }), "scene blob node count inconsistent");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.leaf_cells = 1000; }), "scene blob octree levels or leaf size out of range");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.leaf_cells = 1; }), "scene blob octree does not cover its cells");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.nodes_offset += 4; }), "scene blob section not aligned");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.nodes_offset = h.grid_offset; }),
            "scene blob sections overlap or overrun it");
  // numbers whose sums or products overflow are caught, not wrapped around into range
  EXPECT_EQ(damaged([](SceneBlobHeader& h) { h.nodes_offset = UINT64_MAX - kBlobAlign + 1; }),
            "scene blob sections overlap or overrun it");
  EXPECT_EQ(damaged([](SceneBlobHeader& h) {
              for (int a = 0; a < 3; ++a) h.n[a] = INT32_MAX, h.cells[a] = cell_count(h.degree, INT32_MAX);
              h.stride_y = std::int64_t(INT32_MAX) + 2 * kGridPad;
              h.stride_z = h.stride_y * h.stride_y; // the padded grid's bytes overflow 64 bits
              h.grid_bytes = std::uint64_t(h.stride_z) * std::uint64_t(h.stride_y) * sizeof(float);
            }),
            "scene blob grid strides inconsistent with its sizes");
}

TEST(SceneBlob, AnOctreeOfAnotherVolumeIsRejected) {
  const Volume v = blob_volume();
  std::vector<float> small(4 * 4 * 4, 1.0f);
  const Volume w = Volume::from_samples(small.data(), 4, 4, 4, {1, 1, 1}, {0, 0, 0});
  const Octree tree = Octree::build(w.grid(), 3, 1);
  try {
    scene_blob_layout(v, tree);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "octree of 3x3x3 leaves, the volume needs 22x16x11 (octree built for another volume?)");
  }
}

} // namespace
} // namespace waveiso
