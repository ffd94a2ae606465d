// The CPU renderer against surfaces whose intersection is known exactly.
//
// A sampled r² field  F_i = |i - c|²  is, as a B-spline of degree d = 2 or 3 (no prefilter),
// F(x) = |x - c|² + (d+1)/4 exactly (each axis adds the B-spline's variance (d+1)/12), so the
// isosurface F = iso is the sphere of radius sqrt(iso - (d+1)/4) around c in index space — away
// from the clamped border. A linear field is reproduced exactly by every degree: planes.
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/cpu/render.h"
#include "../r2_sphere.h"
#include "depth_agreement.h"
#include "same_frame.h"

namespace waveiso {
namespace {

struct Sphere {
  Vec3<double> centre; // index space
  double radius;
};

// First intersection of the world ray with the ellipsoid that the index-space sphere is.
double analytic_depth(const Volume& v, Vec3<double> eye, Vec3<double> dir, const Sphere& s) {
  Vec3<double> o, d;
  for (int a = 0; a < 3; ++a) {
    o[a] = (eye[a] - v.origin()[a]) / v.spacing()[a] - s.centre[a];
    d[a] = dir[a] / v.spacing()[a];
  }
  const double A = dot(d, d), B = 2 * dot(o, d), C = dot(o, o) - s.radius * s.radius;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return INFINITY;
  const double t0 = (-B - std::sqrt(disc)) / (2 * A), t1 = (-B + std::sqrt(disc)) / (2 * A);
  if (t0 >= 0) return t0;
  if (t1 >= 0) return t1; // eye inside the sphere
  return INFINITY;
}

void check_sphere(int degree, Composition comp, RootFinder finder, Vec3<double> eye,
                  double depth_tol, int allowed_mask_mismatch) {
  const test::R2Sphere sphere;
  const Volume v = sphere.volume();
  const Sphere s{sphere.centre, test::R2Sphere::kRadius};
  const Octree tree = Octree::build(v.grid(), degree, 4);
  const Camera cam{eye, sphere.world_centre(), {0, 0, 1}, 40.0, 64, 48};
  CpuRenderer renderer(2);
  RenderSettings rs;
  rs.composition = comp;
  rs.root_finder = finder;
  const Frame f = renderer.render(v, tree, cam, float(test::R2Sphere::iso(degree)), rs);
  const test::DepthAgreement a =
      test::compare_depths(cam, f.depth, [&](Vec3<double> dir) { return analytic_depth(v, eye, dir, s); });
  EXPECT_LE(a.mismatched, allowed_mask_mismatch) << "degree " << degree;
  EXPECT_GT(a.compared, 200);
  EXPECT_LE(a.worst, depth_tol) << "degree " << degree << " composition " << int(comp) << " finder " << int(finder);
}

// The root tolerance, 1e-5 of a cell's segment (at most √3 voxels), plus float32 arithmetic on
// coordinates ~ 30 and depths ~ 40 (an ulp of 40 is 3.8e-6): 1e-4 world units is about 25 ulps
// of the depth (measured: 2.1e-5 at most); silhouette pixels whose ray grazes the sphere within
// float rounding may flip (at most a handful).
constexpr double kDepthTol = 1e-4;
TEST(Render, SphereQuadratic) { check_sphere(2, Composition::kSB2, RootFinder::kLR81, {-40, 5, 30}, kDepthTol, 3); }
TEST(Render, SphereCubic) { check_sphere(3, Composition::kSB2, RootFinder::kLR81, {-40, 5, 30}, kDepthTol, 3); }
TEST(Render, SphereCubicEveryMethod) {
  for (Composition c : {Composition::kNaive, Composition::kPF, Composition::kSB0, Composition::kSB1})
    check_sphere(3, c, RootFinder::kLR81, {50, -30, 20}, kDepthTol, 3);
  for (RootFinder f : {RootFinder::kRegulaFalsi, RootFinder::kSturm})
    check_sphere(3, Composition::kSB2, f, {50, -30, 20}, kDepthTol, 3);
  // MR07 converges linearly, and slowest at the near-double roots of grazing rays: in float it
  // stalls within about 1 % of a voxel there (roots/mr07.h).
  check_sphere(3, Composition::kSB2, RootFinder::kMR07, {50, -30, 20}, 1e-2, 3);
}
TEST(Render, EyeInsideTheSphere) {
  check_sphere(3, Composition::kSB2, RootFinder::kLR81, {10.5, 21.0, 12.0}, kDepthTol, 0);
}

TEST(Render, ThreadCountDoesNotChangeTheImage) {
  const Volume v = test::r2_volume(24, {11.3, 12.1, 10.7}, {1, 1, 1}, {0, 0, 0});
  const Octree tree = Octree::build(v.grid(), 3, 4);
  const Camera cam{{-20, -15, 30}, {11, 12, 11}, {0, 0, 1}, 35.0, 50, 37};
  CpuRenderer one(1), two(2), five(5);
  const Frame a = one.render(v, tree, cam, 50.0f, {});
  const Frame b = two.render(v, tree, cam, 50.0f, {});
  const Frame c = five.render(v, tree, cam, 50.0f, {});
  test::expect_same_frame(a, b, "2 threads");
  test::expect_same_frame(a, c, "5 threads");
  EXPECT_GT(a.hits, 100);
}

TEST(Render, DegenerateCamerasAreErrors) {
  const Volume v = test::r2_volume(8, {4, 4, 4}, {1, 1, 1}, {0, 0, 0});
  const Octree tree = Octree::build(v.grid(), 3, 4);
  CpuRenderer r(1);
  EXPECT_THROW(r.render(v, tree, Camera{{1, 1, 1}, {1, 1, 1}, {0, 0, 1}, 40, 8, 8}, 5.0f, {}), std::invalid_argument);
  EXPECT_THROW(r.render(v, tree, Camera{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, 40, 8, 8}, 5.0f, {}), std::invalid_argument);
  EXPECT_THROW(r.render(v, tree, Camera{{0, 0, -9}, {0, 0, 1}, {0, 1, 0}, 0, 8, 8}, 5.0f, {}), std::invalid_argument);
  EXPECT_THROW(r.render(v, tree, Camera{{0, 0, -9}, {0, 0, 1}, {0, 1, 0}, 40, 0, 8}, 5.0f, {}), std::invalid_argument);
}

// The sampling method counts its steps from the eye in 64 bits, in float steps: an eye 2^62
// steps away, or a step below float's normal range, would be undefined (or never end).
TEST(Render, SamplingGridsBeyondTheCounterAreErrors) {
  RenderSettings sampling;
  sampling.method = Method::kSampling;
  const auto message = [&](const Volume& v, Vec3<double> eye) {
    const Octree tree = Octree::build(v.grid(), 3, 4);
    try {
      CpuRenderer(1).render(v, tree, Camera{eye, v.origin(), {0, 0, 1}, 40, 8, 8}, 5.0f, sampling);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(none)");
  };
  const Volume v = test::r2_volume(8, {4, 4, 4}, {1, 1, 1}, {0, 0, 0});
  EXPECT_EQ(message(v, {-40, 3, 2}), "(none)");
  EXPECT_EQ(message(v, {-4e18, 3, 2}).rfind("sampling: the volume reaches ", 0), 0u);
  // a spacing just above float's smallest normal (Volume refuses smaller ones): half of it is not
  const Volume tiny = test::r2_volume(8, {4, 4, 4}, {1.2e-38, 1.2e-38, 1.2e-38}, {0, 0, 0});
  EXPECT_EQ(message(tiny, {-4.8e-37, 3.6e-38, 2.4e-38}).rfind("sampling step of 0.5 voxels is ", 0), 0u);
}

} // namespace
} // namespace waveiso
