// Single algebraic surfaces (paper §4.1): the box-coordinate form, both compositions and the
// frustum form against exact rationals, the first roots of the composed polynomials, and depth
// maps against surfaces whose intersections are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../../src/cpu/flush_denormals.h"
#include "../../src/cpu/frustum_form.h"
#include "../../src/cpu/screen_bounds.h"
#include "../../src/cpu/surface_render.h"
#include "depth_agreement.h"
#include "exact.h"
#include "waveiso/algebraic/trace_surface.h"

namespace waveiso {
namespace {

using test::Q;

constexpr double kEps = std::numeric_limits<float>::epsilon();

struct Term {
  double a;
  int i, j, k;
};

AlgebraicSurface make_surface(const std::vector<Term>& terms, Vec3<double> lo, Vec3<double> hi) {
  int shape[3] = {1, 1, 1};
  for (const Term& t : terms) {
    shape[0] = std::max(shape[0], t.i + 1);
    shape[1] = std::max(shape[1], t.j + 1);
    shape[2] = std::max(shape[2], t.k + 1);
  }
  const std::size_t count = std::size_t(shape[0]) * shape[1] * shape[2];
  std::vector<double> c(count, 0.0);
  for (const Term& t : terms) c[(std::size_t(t.i) * shape[1] + t.j) * shape[2] + t.k] += t.a;
  return AlgebraicSurface(c.data(), shape, lo, hi);
}

long double world_value(const std::vector<Term>& terms, Vec3<double> p) {
  long double v = 0;
  for (const Term& t : terms)
    v += t.a * std::pow((long double)p.x, t.i) * std::pow((long double)p.y, t.j) * std::pow((long double)p.z, t.k);
  return v;
}

// A random polynomial of total degree exactly N and axis degrees at most D (one of them D).
std::vector<Term> random_terms(std::mt19937_64& rng, int N, int D, int extra) {
  std::uniform_real_distribution<double> coeff(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(0, D);
  std::vector<Term> terms;
  int e[3] = {0, 0, 0}, left = N; // a term of degree N with every exponent <= D
  for (int a = 0; a < 3; ++a) {
    e[a] = std::min(D, left);
    left -= e[a];
  }
  terms.push_back({coeff(rng), e[0], e[1], e[2]});
  terms.push_back({coeff(rng), 0, 0, 0});
  while (int(terms.size()) < extra + 2) {
    const int i = exponent(rng), j = exponent(rng), k = exponent(rng);
    if (i + j + k <= N) terms.push_back({coeff(rng), i, j, k});
  }
  return terms;
}

Vec3<double> random_box_corner(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

double coefficient_sum(const SurfaceView& s) {
  double sum = 0;
  for (int t = 0; t < s.term_count; ++t) sum += std::abs(s.terms[t].a);
  return sum;
}

// ---- the box-coordinate form ------------------------------------------------------------------

TEST(AlgebraicSurface, BoxCoordinatesKeepTheFunctionAndItsGradient) {
  std::mt19937_64 rng(test::test_seed());
  for (int trial = 0; trial < 200; ++trial) {
    const int D = 1 + trial % kMaxAxisDegree, N = D + int(rng() % (2 * D + 1));
    const std::vector<Term> terms = random_terms(rng, N, D, 6);
    const Vec3<double> lo = random_box_corner(rng, -3, 0), hi = lo + Vec3<double>{0.5, 1.0, 2.0};
    const AlgebraicSurface surface = make_surface(terms, lo, hi);
    const SurfaceView& s = surface.view();
    ASSERT_EQ(s.degree, N) << "trial " << trial;
    ASSERT_EQ(s.tensor_degree, D) << "trial " << trial;
    const double bound = coefficient_sum(s); // |f| and the rounding scale in box coordinates
    std::uniform_real_distribution<double> u(0, 1);
    for (int n = 0; n < 20; ++n) {
      const Vec3<double> p{lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y), lo.z + u(rng) * (hi.z - lo.z)};
      const Vec3<float> pb = to_box(s, Vec3<float>{float(p.x), float(p.y), float(p.z)});
      const SurfaceGradient got = evaluate_surface(s, pb);
      // The reference at the float point that was evaluated, mapped back exactly.
      Vec3<double> pf;
      for (int a = 0; a < 3; ++a) pf[a] = double(s.centre[a]) + double(s.half[a]) * double(pb[a]);
      const long double ref = surface.scale() * world_value(terms, pf);
      EXPECT_NEAR(double(got.value), double(ref), 32 * N * kEps * bound) << "trial " << trial;
      const double h = 1e-6;
      for (int a = 0; a < 3; ++a) { // world gradient by a long-double central difference of the reference
        Vec3<double> p1 = pf, p0 = pf;
        p1[a] += h;
        p0[a] -= h;
        const double ref_g = double(surface.scale() * (world_value(terms, p1) - world_value(terms, p0)) / (2 * h));
        const double got_g = double(got.gradient[a]) * double(s.inv_half[a]);
        EXPECT_NEAR(got_g, ref_g, 1e-4 * N * bound * s.inv_half[a]) << "trial " << trial << " axis " << a;
      }
    }
  }
}

TEST(AlgebraicSurface, BadInputIsAnError) {
  const Vec3<double> lo{-1, -1, -1}, hi{1, 1, 1};
  const double c[8] = {1, 0, 0, 0, 0, 0, 0, -1};
  const int shape[3] = {2, 2, 2};
  EXPECT_NO_THROW(AlgebraicSurface(c, shape, lo, hi));
  const int too_big[3] = {8, 1, 1}, empty[3] = {2, 0, 2};
  std::vector<double> eight(8, 1.0);
  EXPECT_THROW(AlgebraicSurface(eight.data(), too_big, lo, hi), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(c, empty, lo, hi), std::invalid_argument);
  const double nan[8] = {1, 0, 0, std::nan(""), 0, 0, 0, -1};
  EXPECT_THROW(AlgebraicSurface(nan, shape, lo, hi), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(c, shape, {-1, 1, -1}, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(c, shape, {-1, -1, -1}, {1, INFINITY, 1}), std::invalid_argument);
  // a box whose extent overflows double, or whose centre and half size do not fit a float
  EXPECT_THROW(AlgebraicSurface(c, shape, {-1e308, -1, -1}, {1e308, 1, 1}), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(c, shape, {-1, -1, 1e39}, {1, 1, 2e39}), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(c, shape, {-1, -1, 0}, {1, 1, 1e-300}), std::invalid_argument);
  const double constant[8] = {5, 0, 0, 0, 0, 0, 0, 0}, zero[8] = {};
  EXPECT_THROW(AlgebraicSurface(constant, shape, lo, hi), std::invalid_argument);
  EXPECT_THROW(AlgebraicSurface(zero, shape, lo, hi), std::invalid_argument);
}

// ---- compositions against exact rationals -----------------------------------------------------

std::vector<Q> poly_mul(const std::vector<Q>& a, const std::vector<Q>& b) {
  std::vector<Q> r(a.size() + b.size() - 1, Q(0));
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

// Power-form coefficients of f(p0 + s (p1 - p0)), exactly, from the view's float coefficients.
std::vector<Q> exact_composition(const SurfaceView& s, const float (&p0)[3], const float (&p1)[3]) {
  std::vector<Q> g(1, Q(0));
  for (int t = 0; t < s.term_count; ++t) {
    std::vector<Q> m(1, Q(s.terms[t].a));
    for (int a = 0; a < 3; ++a) {
      const std::vector<Q> line{Q(p0[a]), Q(p1[a]) - Q(p0[a])};
      for (int e = 0; e < s.terms[t].e[a]; ++e) m = poly_mul(m, line);
    }
    if (m.size() > g.size()) g.resize(m.size(), Q(0));
    for (size_t i = 0; i < m.size(); ++i) g[i] += m[i];
  }
  return g;
}

// Bernstein coefficients of degree M >= deg of a power-form polynomial.
std::vector<Q> to_bernstein_exact(std::vector<Q> a, int M) {
  a.resize(M + 1, Q(0));
  std::vector<Q> b(M + 1, Q(0));
  for (int k = 0; k <= M; ++k)
    for (int i = 0; i <= k; ++i) b[k] += a[i] * test::binom_q(k, i) / test::binom_q(M, i);
  return b;
}

template <int N>
void expect_near_exact(const Bernstein<N, float>& got, const std::vector<Q>& ref, double tol, int trial) {
  for (int k = 0; k <= N; ++k) EXPECT_NEAR(double(got[k]), ref[k].get_d(), tol) << "trial " << trial << " k " << k;
}

// Dynamic: the run-time-bounds variant (any D); otherwise the unrolled one (D <= 3).
template <SurfaceComposition C, int N, int D, bool Dynamic = (D > kMaxUnrolledDegree)>
void check_composition(int trials) {
  std::mt19937_64 rng(test::test_seed() + 31 * N + D);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int trial = 0; trial < trials; ++trial) {
    const AlgebraicSurface surface = make_surface(random_terms(rng, C == SurfaceComposition::kTensor ? 3 * D : N, D,
                                                               trial % 2 ? 3 : 40),
                                                  {-1, -2, 0}, {2, 1, 1});
    const SurfaceView& s = surface.view();
    ASSERT_EQ(composed_degree(C, s), N);
    float p0[3], p1[3];
    for (int a = 0; a < 3; ++a) {
      p0[a] = u(rng);
      p1[a] = u(rng);
    }
    Bernstein<N, float> got;
    using H = SurfaceComposition;
    if constexpr (C == H::kHomogeneous && Dynamic) got = unscale(compose_homogeneous_dynamic<N, float>(s, p0, p1));
    else if constexpr (C == H::kHomogeneous) got = unscale(compose_homogeneous<N, D, float>(s, p0, p1));
    else if constexpr (Dynamic) got = unscale(compose_tensor_dynamic<D, float>(s, p0, p1));
    else got = unscale(compose_tensor<D, float>(s, p0, p1));
    // Each term's Bernstein coefficients are products of coordinates in [-1, 1] (times |a|):
    // the rounding scale is the coefficient sum.
    const double tol = 8 * N * kEps * coefficient_sum(s);
    expect_near_exact<N>(got, to_bernstein_exact(exact_composition(s, p0, p1), N), tol, trial);
  }
}

TEST(SurfaceComposition, HomogeneousMatchesExactRationals) {
  check_composition<SurfaceComposition::kHomogeneous, 1, 1>(100);
  check_composition<SurfaceComposition::kHomogeneous, 3, 1>(100);
  check_composition<SurfaceComposition::kHomogeneous, 2, 2>(100);
  check_composition<SurfaceComposition::kHomogeneous, 6, 2>(100);
  check_composition<SurfaceComposition::kHomogeneous, 5, 3>(100);
  check_composition<SurfaceComposition::kHomogeneous, 9, 3>(100);
  check_composition<SurfaceComposition::kHomogeneous, 3, 1, true>(100);
  check_composition<SurfaceComposition::kHomogeneous, 9, 3, true>(100);
  // the CUDA backend's kernels for tensor degrees 1..3 below total degree 3D (surface_kernel.cuh)
  check_composition<SurfaceComposition::kHomogeneous, 2, 1, true>(100);
  check_composition<SurfaceComposition::kHomogeneous, 4, 2, true>(100);
  check_composition<SurfaceComposition::kHomogeneous, 5, 3, true>(100);
  check_composition<SurfaceComposition::kHomogeneous, 7, 3, true>(100);
  check_composition<SurfaceComposition::kHomogeneous, 8, 4>(50);
  check_composition<SurfaceComposition::kHomogeneous, 13, 5>(50);
  check_composition<SurfaceComposition::kHomogeneous, 6, 6>(50);
  check_composition<SurfaceComposition::kHomogeneous, 18, 6>(50);
}

TEST(SurfaceComposition, TensorMatchesExactRationals) {
  check_composition<SurfaceComposition::kTensor, 3, 1>(100);
  check_composition<SurfaceComposition::kTensor, 6, 2>(100);
  check_composition<SurfaceComposition::kTensor, 9, 3>(100);
  check_composition<SurfaceComposition::kTensor, 9, 3, true>(100);
  check_composition<SurfaceComposition::kTensor, 12, 4>(50);
  check_composition<SurfaceComposition::kTensor, 15, 5>(50);
  check_composition<SurfaceComposition::kTensor, 18, 6>(50);
}

// The Figure 4 surfaces (sparse, with gaps in their term degrees: (c) has terms of degree 0, 2,
// 3 and 9 only), which the renderer composes homogeneously by default, in both forms.
template <int D>
void check_figure4_composition(const AlgebraicSurface& surface, std::uint64_t seed) {
  const SurfaceView& s = surface.view();
  ASSERT_EQ(s.degree, 3 * D);
  ASSERT_EQ(s.tensor_degree, D);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const double tol = 8 * 3 * D * kEps * coefficient_sum(s);
  for (int trial = 0; trial < 200; ++trial) {
    float p0[3], p1[3];
    for (int a = 0; a < 3; ++a) {
      p0[a] = u(rng);
      p1[a] = u(rng);
    }
    const std::vector<Q> exact = to_bernstein_exact(exact_composition(s, p0, p1), 3 * D);
    expect_near_exact<3 * D>(unscale(compose_homogeneous<3 * D, D, float>(s, p0, p1)), exact, tol, trial);
    expect_near_exact<3 * D>(unscale(compose_tensor<D, float>(s, p0, p1)), exact, tol, trial);
  }
}

TEST(SurfaceComposition, Figure4SurfacesMatchExactRationals) {
  const std::uint64_t seed = test::test_seed();
  check_figure4_composition<1>(make_surface({{1, 1, 0, 0}, {1, 0, 1, 0}, {1, 0, 0, 1}, {1, 1, 1, 1}, {-1, 0, 0, 0}},
                                            {-2, -2, -2}, {2, 2, 2}), seed);
  check_figure4_composition<2>(make_surface({{4, 2, 0, 0}, {4, 0, 2, 0}, {4, 0, 0, 2}, {16, 1, 1, 1}, {1, 2, 2, 2},
                                             {-1, 0, 0, 0}}, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}), seed + 1);
  check_figure4_composition<3>(make_surface({{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 3, 3, 3}, {-1, 2, 1, 0},
                                             {-1, 0, 0, 0}}, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}), seed + 2);
}

// The tensor form of a surface whose total degree is below 3D is the elevated homogeneous one.
TEST(SurfaceComposition, TensorIsTheElevatedHomogeneousForm) {
  const AlgebraicSurface sphere = make_surface({{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-0.5, 0, 0, 0}},
                                               {-1, -1, -1}, {1, 1, 1});
  const SurfaceView& s = sphere.view();
  ASSERT_EQ(s.degree, 2);
  ASSERT_EQ(composed_degree(SurfaceComposition::kTensor, s), 6);
  const float p0[3] = {-0.9f, 0.3f, -0.7f}, p1[3] = {0.8f, -0.2f, 0.95f};
  const Bernstein<2, float> low = unscale(compose_homogeneous<2, 2, float>(s, p0, p1));
  const Bernstein<6, float> high = unscale(compose_tensor<2, float>(s, p0, p1));
  for (float x : {0.0f, 0.1f, 0.37f, 0.5f, 0.81f, 1.0f}) EXPECT_NEAR(evaluate(low, x), evaluate(high, x), 1e-6f);
}

// ---- first roots of composed polynomials -------------------------------------------------------

// Every finder returns the first root of the composed float polynomial in [0, 1], checked
// against an exact Sturm sequence on its exact rational value, where that root is well
// conditioned (|g'| not tiny: grazing rays may go either way, DESIGN §1).
template <RootFinder F>
void check_first_roots(double tol) {
  const AlgebraicSurface surface = make_surface({{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 3, 3, 3},
                                                 {-1, 2, 1, 0}, {-1, 0, 0, 0}}, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5});
  const SurfaceView& s = surface.view();
  std::mt19937_64 rng(test::test_seed() + int(F));
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const RootOptions<float> opt{5, 1e-6f};
  int checked = 0;
  for (int trial = 0; trial < 150; ++trial) {
    float p0[3], p1[3];
    for (int a = 0; a < 3; ++a) {
      p0[a] = u(rng);
      p1[a] = u(rng);
    }
    const Bernstein<9, float> g = unscale(compose_tensor<3, float>(s, p0, p1));
    const std::vector<Q> power = exact_composition(s, p0, p1);
    const std::optional<Q> root = test::ExactFirstRoot(power).find(32); // 2^-32: far below tol
    const RootResult<float> r = find_first_root<F>(g, opt);
    if (!root) {
      // no root at all: a finder may only report one at a tangential near-contact
      if (r.hit()) {
        EXPECT_LT(std::abs(test::power_value(power, Q(r.s)).get_d()), 1e-4) << "trial " << trial;
      }
      continue;
    }
    std::vector<Q> derivative(power.size() > 1 ? power.size() - 1 : 1, Q(0));
    for (size_t i = 1; i < power.size(); ++i) derivative[i - 1] = power[i] * long(i);
    const double slope = std::abs(test::power_value(derivative, *root).get_d());
    if (slope < 0.05) continue;
    ASSERT_TRUE(r.hit()) << "trial " << trial;
    // The float polynomial differs from the exact one by the composition's rounding (the bound
    // of check_composition); at a simple root that moves it by at most that over the slope.
    const double moved = 2 * 8 * 9 * kEps * coefficient_sum(s) / slope;
    EXPECT_NEAR(double(r.s), root->get_d(), tol + moved) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(SurfaceRoots, EveryFinderFindsTheFirstRoot) {
  check_first_roots<RootFinder::kLR81>(1e-5);
  check_first_roots<RootFinder::kRegulaFalsi>(1e-5);
  check_first_roots<RootFinder::kSturm>(1e-5);
  check_first_roots<RootFinder::kMR07>(1e-4); // linear convergence from one side (roots/mr07.h)
}

// ---- the frustum form --------------------------------------------------------------------------

TEST(FrustumForm, RestrictionIsTheSubdivision) {
  std::mt19937_64 rng(test::test_seed());
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), v(0.0f, 1.0f);
  for (int trial = 0; trial < 500; ++trial) {
    Bernstein<9, float> g;
    for (int k = 0; k <= 9; ++k) g[k] = u(rng);
    float a = v(rng), b = v(rng);
    if (a > b) std::swap(a, b);
    if (trial % 5 == 0) a = 0.0f;
    if (trial % 7 == 0) b = 1.0f;
    const Bernstein<9, float> r = restrict_to(g, a, b);
    for (float s : {0.0f, 0.25f, 0.6f, 1.0f}) {
      Bernstein<9, double> gd;
      for (int k = 0; k <= 9; ++k) gd[k] = g[k];
      const double ref = evaluate(gd, double(a) + double(s) * (double(b) - double(a)));
      EXPECT_NEAR(double(evaluate(r, s)), ref, 64 * kEps) << "trial " << trial;
    }
  }
}

// Each pixel's w-polynomial, read from the tables, is f along that pixel's ray.
TEST(FrustumForm, RayPolynomialsAreTheSurfaceAlongTheRays) {
  const std::vector<Term> terms{{4, 2, 0, 0}, {4, 0, 2, 0}, {4, 0, 0, 2}, {16, 1, 1, 1}, {1, 2, 2, 2}, {-1, 0, 0, 0}};
  const AlgebraicSurface surface = make_surface(terms, {-1, -1.2, -0.8}, {1.1, 1, 1});
  const SurfaceView& s = surface.view();
  for (const Vec3<double> eye : {Vec3<double>{4, -5, 3}, Vec3<double>{0.2, 0.1, -0.3}}) { // outside, inside the box
    const Camera camera{eye, {0, 0, 0}, {0, 0, 1}, 50, 40, 30};
    const CameraFrame cam = make_camera_frame(camera);
    const FrustumForm form(s, cam, screen_bounds(s, cam));
    const FrustumView fv = form.view();
    ASSERT_GT(fv.cols, 0);
    double worst = 0, largest = 0;
    for (int r = fv.row0; r < fv.row0 + fv.rows; r += 3)
      for (int c = fv.col0; c < fv.col0 + fv.cols; c += 3) {
        const Bernstein<6, float> g = frustum_ray_polynomial<6>(fv, r, c);
        const double ndc_x = ((c + 0.5) / cam.width * 2.0 - 1.0) * cam.scale_x;
        const double ndc_y = (1.0 - (r + 0.5) / cam.height * 2.0) * cam.scale_y;
        const Vec3<double> D = cam.forward + ndc_x * cam.right + ndc_y * cam.up;
        for (double w : {0.0, 0.3, 0.77, 1.0}) {
          const Vec3<double> p = cam.eye + (fv.z_near + w * (fv.z_far - fv.z_near)) * D;
          const double ref = double(surface.scale() * world_value(terms, p));
          worst = std::max(worst, std::abs(double(evaluate(g, float(w))) - ref));
          largest = std::max(largest, std::abs(ref));
        }
      }
    // The frustum reaches beyond the box, where |f| grows like |p|^6: relative to the largest
    // value met, float tables and a float evaluation.
    EXPECT_LT(worst, 1e-5 * largest) << "eye " << eye.x;
    EXPECT_GT(largest, 0.0);
  }
}

// The pixels of `camera` whose centre rays meet the box of `s` (a slab test in double), each
// expected inside the screen bounds (the renderer traces no other).
int expect_bounds_hold_the_box(const SurfaceView& s, const Camera& camera) {
  const CameraFrame cam = make_camera_frame(camera);
  const ScreenBounds b = screen_bounds(s, cam);
  int inside = 0;
  for (int r = 0; r < cam.height; ++r)
    for (int c = 0; c < cam.width; ++c) {
      const Vec3<double> d = cam.direction(r, c);
      double t0 = 0, t1 = INFINITY;
      for (int a = 0; a < 3; ++a) {
        const double lo = double(s.centre[a]) - double(s.half[a]), hi = double(s.centre[a]) + double(s.half[a]);
        double ta = (lo - camera.eye[a]) / d[a], tb = (hi - camera.eye[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (!(t0 <= t1)) continue;
      ++inside;
      EXPECT_TRUE(r >= b.row0 && r < b.row0 + b.rows && c >= b.col0 && c < b.col0 + b.cols)
          << "eye " << camera.eye.x << " " << camera.eye.y << " " << camera.eye.z << " pixel " << r << "," << c;
    }
  return inside;
}

TEST(ScreenBounds, HoldEveryRayThatMeetsTheBox) {
  const AlgebraicSurface surface = make_surface({{1, 1, 0, 0}, {-0.5, 0, 0, 0}}, {-1, -2, 0.5}, {2, 1, 1.5});
  std::mt19937_64 rng(test::test_seed());
  std::uniform_real_distribution<double> u(-6, 6);
  int inside = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3<double> eye = trial % 10 == 0 ? Vec3<double>{0.5, -0.5, 1.0} : Vec3<double>{u(rng), u(rng), u(rng)};
    const Camera camera{eye, {0.3, -0.4, 1.0}, {0, 0, 1}, 20.0 + trial, 37, 29};
    if (!camera_problem(camera)) inside += expect_bounds_hold_the_box(surface.view(), camera);
  }
  EXPECT_GT(inside, 1000);
}

// An eye a hair above a face, looking straight at it: the face's corners are barely in front,
// and their images lie far beyond any int. The bounds must still hold the whole view (every
// ray meets the box), not wrap around to an empty rectangle.
TEST(ScreenBounds, EyeJustOutsideAFaceSeesTheWholeBox) {
  const AlgebraicSurface surface = make_surface({{1, 1, 0, 0}, {-0.5, 0, 0, 0}}, {-1, -2, 0.5}, {2, 1, 1.5});
  for (const double gap : {1e-3, 1e-9, 1e-15}) {
    const Camera camera{{0.5, -0.5, 1.5 + gap}, {0.5, -0.5, 1.0}, {0, 1, 0}, 60.0, 37, 29};
    EXPECT_EQ(expect_bounds_hold_the_box(surface.view(), camera), 37 * 29) << "gap " << gap;
  }
}

TEST(FrustumForm, BoxBehindTheEyeIsNotInView) {
  const AlgebraicSurface surface = make_surface({{1, 1, 0, 0}, {-0.5, 0, 0, 0}}, {-1, -1, -1}, {1, 1, 1});
  const CameraFrame cam = make_camera_frame(Camera{{0, 0, 5}, {0, 0, 9}, {0, 1, 0}, 40, 16, 16});
  const FrustumForm form(surface.view(), cam, screen_bounds(surface.view(), cam));
  EXPECT_EQ(form.view().cols, 0);
}

// ---- rendered depth -----------------------------------------------------------------------------

// The sphere |p - c| = R inside the box: every method and finder against the closed form.
double sphere_depth(Vec3<double> eye, Vec3<double> dir, Vec3<double> c, double R) {
  const Vec3<double> o = eye - c;
  const double B = dot(o, dir), C = dot(o, o) - R * R, disc = B * B - C;
  if (disc < 0) return INFINITY;
  const double t0 = -B - std::sqrt(disc), t1 = -B + std::sqrt(disc);
  return t0 >= 0 ? t0 : (t1 >= 0 ? t1 : INFINITY);
}

void check_sphere(const SurfaceSettings& settings, Vec3<double> eye, double tol, int allowed_mismatch) {
  const Vec3<double> c{0.3, -0.2, 0.1};
  const double R = 0.8;
  const AlgebraicSurface sphere = make_surface({{1, 2, 0, 0}, {-2 * c.x, 1, 0, 0}, {1, 0, 2, 0}, {-2 * c.y, 0, 1, 0},
                                                {1, 0, 0, 2}, {-2 * c.z, 0, 0, 1}, {dot(c, c) - R * R, 0, 0, 0}},
                                               {-1, -1.5, -1}, {1.5, 1, 1.2});
  const Camera camera{eye, c, {0, 0, 1}, 40, 48, 40};
  CpuSurfaceRenderer renderer(2);
  const SurfaceFrame f = renderer.render(sphere, camera, settings);
  const test::DepthAgreement a = test::compare_depths(
      camera, f.frame.depth, [&](Vec3<double> dir) { return sphere_depth(camera.eye, dir, c, R); });
  EXPECT_LE(a.mismatched, allowed_mismatch)
      << "method " << int(settings.method) << " finder " << int(settings.root_finder);
  EXPECT_GT(a.compared, 300);
  EXPECT_LE(a.worst, tol) << "method " << int(settings.method) << " finder " << int(settings.root_finder);
}

// float rays over a box of size ~2.5 seen from ~4 away: 2e-4 world units is ~100 ulps of the
// depth; silhouette rays that graze the sphere within rounding may flip (a handful).
// The renderer's denormal flushing (flush_denormals.h): on inside the scope, off again after it.
TEST(SurfaceRender, DenormalsAreFlushedInsideTheTileScopeOnly) {
#ifdef WAVEISO_HAS_MXCSR
  volatile float tiny = std::numeric_limits<float>::min(); // 2^-126, the smallest normal float
  volatile float half = 0.5f;
  const unsigned before = _mm_getcsr();
  {
    const cpu::FlushDenormals flush;
    EXPECT_EQ(tiny * half, 0.0f); // flush to zero: the denormal result 2^-127 becomes 0
    volatile float denormal_bits = std::numeric_limits<float>::denorm_min();
    EXPECT_EQ(denormal_bits * 1.0f, 0.0f); // denormals are zero: an operand too
  }
  EXPECT_EQ(_mm_getcsr(), before);
  EXPECT_GT(tiny * half, 0.0f); // gradual underflow again
#else
  GTEST_SKIP() << "no MXCSR on this architecture: FlushDenormals does nothing";
#endif
}

TEST(SurfaceRender, SphereEveryMethodAndFinder) {
  for (SurfaceMethod m : {SurfaceMethod::kExact, SurfaceMethod::kFrustum})
    for (RootFinder f : {RootFinder::kLR81, RootFinder::kRegulaFalsi, RootFinder::kSturm, RootFinder::kMR07}) {
      SurfaceSettings st;
      st.method = m;
      st.root_finder = f;
      st.tolerance = 1e-6f;
      check_sphere(st, {3, -2.5, 1.5}, f == RootFinder::kMR07 ? 2e-3 : 2e-4, 3);
    }
  SurfaceSettings tensor; // degree 6 for a degree-2 surface: the same sphere
  tensor.composition = SurfaceComposition::kTensor;
  check_sphere(tensor, {3, -2.5, 1.5}, 2e-4, 3);
  SurfaceSettings paper; // Figure 4's setting: 6(d+1) LR81 iterations, no tolerance
  paper.tolerance = 0.0f;
  check_sphere(paper, {3, -2.5, 1.5}, 2e-4, 3);
  paper.method = SurfaceMethod::kFrustum;
  check_sphere(paper, {3, -2.5, 1.5}, 2e-4, 3);
}

TEST(SurfaceRender, EyeInsideTheSphere) {
  for (SurfaceMethod m : {SurfaceMethod::kExact, SurfaceMethod::kFrustum}) {
    SurfaceSettings st;
    st.method = m;
    check_sphere(st, {0.4, -0.1, 0.3}, 2e-4, 0);
  }
}

// A plane crossing the box: hits only where the plane is inside the box (first root in the box).
TEST(SurfaceRender, OnlyTheBoxIsRendered) {
  const AlgebraicSurface plane = make_surface({{1, 1, 0, 0}, {-0.25, 0, 0, 0}}, {-1, -1, -1}, {1, 1, 1}); // x = 0.25
  const Camera camera{{4, 0.2, 0.1}, {0, 0, 0}, {0, 0, 1}, 60, 41, 31};
  const CameraFrame cam = make_camera_frame(camera);
  CpuSurfaceRenderer renderer(1);
  for (SurfaceMethod m : {SurfaceMethod::kExact, SurfaceMethod::kFrustum}) {
    SurfaceSettings st;
    st.method = m;
    const SurfaceFrame f = renderer.render(plane, camera, st);
    int hits = 0;
    for (int r = 0; r < camera.height; ++r)
      for (int c = 0; c < camera.width; ++c) {
        const Vec3<double> d = cam.direction(r, c);
        const double t = (0.25 - cam.eye.x) / d.x;
        const Vec3<double> p = cam.eye + t * d;
        const bool inside = std::abs(p.y) < 1 - 1e-4 && std::abs(p.z) < 1 - 1e-4;
        const bool outside = std::abs(p.y) > 1 + 1e-4 || std::abs(p.z) > 1 + 1e-4;
        const float got = f.frame.depth[std::size_t(r) * camera.width + c];
        if (inside) {
          EXPECT_NEAR(double(got), t, 1e-4) << "pixel " << r << "," << c;
          ++hits;
        }
        if (outside) {
          EXPECT_TRUE(std::isinf(got)) << "pixel " << r << "," << c;
        }
      }
    EXPECT_GT(hits, 200);
  }
}

// Our method and the frustum form draw the same Figure 4 (c) surface.
TEST(SurfaceRender, ExactAndFrustumAgree) {
  const AlgebraicSurface surface = make_surface({{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 3, 3, 3},
                                                 {-1, 2, 1, 0}, {-1, 0, 0, 0}}, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5});
  const Camera camera{{6, -7, 5}, {0, 0, 0}, {0, 0, 1}, 35, 160, 120};
  CpuSurfaceRenderer renderer(2);
  SurfaceSettings exact, frustum;
  frustum.method = SurfaceMethod::kFrustum;
  const SurfaceFrame a = renderer.render(surface, camera, exact), b = renderer.render(surface, camera, frustum);
  EXPECT_EQ(a.box_rays, b.box_rays);
  int both = 0, differ = 0, far = 0;
  for (std::size_t p = 0; p < a.frame.depth.size(); ++p) {
    const float x = a.frame.depth[p], y = b.frame.depth[p];
    if (std::isinf(x) != std::isinf(y)) {
      ++differ;
      continue;
    }
    if (std::isinf(x)) continue;
    ++both;
    if (std::abs(x - y) > 1e-3f) ++far;
  }
  EXPECT_GT(both, 1000);
  // Grazing rays near the spikes' silhouettes (tangential contacts) may go either way.
  EXPECT_LE(differ, both / 200);
  EXPECT_LE(far, both / 200);
}

// A box far thinner than float's resolution at its distance: its nearest and farthest depths
// round to one float, and the frustum was divided by its zero depth (every ray missed,
// silently). The frustum method now says it cannot resolve the box.
TEST(SurfaceRender, FrustumOfABoxThinnerThanFloatAtItsDistance) {
  const AlgebraicSurface plane = make_surface({{1, 0, 0, 1}}, {-1, -1, -1e-7}, {1, 1, 1e-7}); // z = 0
  const Camera camera{{0, 0, 100}, {0, 0, 0}, {0, 1, 0}, 1.0, 16, 12};
  CpuSurfaceRenderer renderer(1);
  SurfaceSettings frustum;
  frustum.method = SurfaceMethod::kFrustum;
  try {
    renderer.render(plane, camera, frustum);
    FAIL() << "rendered";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("frustum: the box spans 2e-07 of depth at distance 100, below float's "
                                          "resolution there", 0), 0u) << e.what();
  }
}

TEST(SurfaceRender, ThreadCountDoesNotChangeTheImage) {
  const AlgebraicSurface surface = make_surface({{1, 1, 0, 0}, {1, 0, 1, 0}, {1, 0, 0, 1}, {1, 1, 1, 1}, {-1, 0, 0, 0}},
                                                {-2, -2, -2}, {2, 2, 2});
  const Camera camera{{7, -6, 5}, {0, 0, 0}, {0, 0, 1}, 35, 50, 37};
  CpuSurfaceRenderer one(1), three(3);
  for (SurfaceMethod m : {SurfaceMethod::kExact, SurfaceMethod::kFrustum}) {
    SurfaceSettings st;
    st.method = m;
    const SurfaceFrame a = one.render(surface, camera, st), b = three.render(surface, camera, st);
    EXPECT_EQ(a.frame.rgba, b.frame.rgba);
    EXPECT_EQ(a.frame.depth, b.frame.depth);
    EXPECT_GT(a.frame.hits, 100);
  }
}

TEST(SurfaceRender, DegenerateCamerasAreErrors) {
  const AlgebraicSurface surface = make_surface({{1, 1, 0, 0}, {-0.5, 0, 0, 0}}, {-1, -1, -1}, {1, 1, 1});
  CpuSurfaceRenderer r(1);
  EXPECT_THROW(r.render(surface, Camera{{1, 1, 1}, {1, 1, 1}, {0, 0, 1}, 40, 8, 8}, {}), std::invalid_argument);
  EXPECT_THROW(r.render(surface, Camera{{0, 0, -9}, {0, 0, 1}, {0, 1, 0}, 40, 0, 8}, {}), std::invalid_argument);
  SurfaceSettings bad;
  bad.tolerance = -1.0f;
  EXPECT_THROW(r.render(surface, Camera{{0, 0, -9}, {0, 0, 1}, {0, 1, 0}, 40, 8, 8}, bad), std::invalid_argument);
}

} // namespace
} // namespace waveiso
