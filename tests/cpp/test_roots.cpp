// Root finders (paper §3.3, Table 2) against an exact Sturm reference over Q (exact.h).
//
// Properties, on seeded random polynomials (seed printed on failure):
//   * never a root outside [0, 1];
//   * never a miss where the exact polynomial changes sign on [0, 1];
//   * the root reported is the first one: in tolerance mode within tol + rounding of the exact
//     first root, for polynomials whose first root is simple and separated from the next;
//   * no hit where the exact polynomial keeps a margin from zero on [0, 1].
// Tangential (double) roots are documented behaviour, tested separately.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "exact.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

namespace waveiso {
namespace {

using test::Q;

constexpr RootFinder kAll[] = {RootFinder::kLR81, RootFinder::kMR07, RootFinder::kRegulaFalsi,
                               RootFinder::kSturm};
const char* name(RootFinder f) {
  switch (f) {
    case RootFinder::kLR81: return "LR81";
    case RootFinder::kMR07: return "MR07";
    case RootFinder::kRegulaFalsi: return "RF";
    case RootFinder::kSturm: return "Sturm";
  }
  return "?";
}

template <int N, class T>
RootResult<T> solve(RootFinder f, const Bernstein<N, T>& g, const RootOptions<T>& o) {
  switch (f) {
    case RootFinder::kLR81: return find_first_root<RootFinder::kLR81>(g, o);
    case RootFinder::kMR07: return find_first_root<RootFinder::kMR07>(g, o);
    case RootFinder::kRegulaFalsi: return find_first_root<RootFinder::kRegulaFalsi>(g, o);
    case RootFinder::kSturm: return find_first_root<RootFinder::kSturm>(g, o);
  }
  return {};
}

template <int N>
std::vector<Q> exact_power(const Bernstein<N, double>& g) {
  std::vector<Q> b(N + 1);
  for (int i = 0; i <= N; ++i) b[i] = Q(g[i]);
  return test::bernstein_to_power_exact(b);
}

// c · prod (s - r_i) · prod ((s - a_j)^2 + w_j^2): the real roots r_i are where we put them
// (after rounding to double the exact reference is recomputed anyway).
template <int N>
Bernstein<N, double> constructed(std::mt19937_64& rng, int real_roots, double lo, double hi) {
  std::uniform_real_distribution<double> root(lo, hi), centre(-0.5, 1.5), width(0.05, 1.0);
  Power<0, double> one{{1.0}};
  Power<N, double> p{};
  double acc[N + 1] = {1.0};
  int deg = 0;
  auto mul = [&](const double* f, int df) {
    double r[N + 1] = {};
    for (int i = 0; i <= deg; ++i)
      for (int j = 0; j <= df; ++j) r[i + j] += acc[i] * f[j];
    deg += df;
    for (int i = 0; i <= deg; ++i) acc[i] = r[i];
  };
  for (int i = 0; i < real_roots; ++i) {
    const double f[2] = {-root(rng), 1.0};
    mul(f, 1);
  }
  while (deg + 2 <= N) {
    const double a = centre(rng), w = width(rng);
    const double f[3] = {a * a + w * w, -2 * a, 1.0};
    mul(f, 2);
  }
  (void)one;
  const double scale = std::uniform_real_distribution<double>(-300, 300)(rng);
  for (int i = 0; i <= N; ++i) p[i] = (i <= deg) ? acc[i] * scale : 0.0;
  return to_bernstein(p);
}

// MR07 converges linearly and stores one knot per iteration, so its tolerance mode reaches the
// tolerance only within its knot capacity, and its stopping rule (the change of the estimate)
// understates the error of a slow linear convergence. Contract tested: the first root is found,
// to 1e-6 (double) within the capacity, else to a coarse 1e-3.
template <int N, class T>
void check_mr07_tolerance(const Bernstein<N, T>& g, double first_root) {
  constexpr int kCapacity = 48;
  RootOptions<T> o;
  o.tolerance = T(std::is_same_v<T, float> ? 1e-6 : 1e-12);
  const auto r = find_first_root_mr07<N, kCapacity>(g, o);
  ASSERT_TRUE(r.hit());
  const double allowed = r.iterations < kCapacity ? (std::is_same_v<T, float> ? 1e-3 : 1e-6) : 1e-3;
  ASSERT_NEAR(double(r.s), first_root, allowed) << "iterations=" << r.iterations;
}

template <int N>
void property_test(std::uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  int hits = 0, misses = 0;
  for (int c = 0; c < cases; ++c) {
    const int real_roots = std::uniform_int_distribution<int>(0, N)(rng);
    const auto g = constructed<N>(rng, real_roots, -0.3, 1.3);
    const auto a = exact_power(g);
    const test::ExactFirstRoot ref(a);
    const auto r1 = ref.find();
    // Conditioning of the exact first root: distance to the next root and |g'| there.
    bool well_posed = false, has_sign_change = false, clear_miss = false;
    const Q g0 = test::power_value(a, 0), g1 = test::power_value(a, 1);
    has_sign_change = sgn(g0) * sgn(g1) < 0;
    double scale = 0;
    for (int i = 0; i <= N; ++i) scale = std::max(scale, std::abs(g[i]));
    if (r1) {
      const Q eps(1, 1000);
      well_posed = ref.count(*r1 - eps, *r1 + eps) == 1 && *r1 > eps && *r1 < 1 - eps;
      Q d = 0; // g'(r1)
      for (int i = static_cast<int>(a.size()) - 1; i >= 1; --i) d = d * *r1 + a[i] * i;
      well_posed = well_posed && std::abs(d.get_d()) > 1e-3 * scale;
    } else {
      // margin from zero on a fine grid (and no root): a hit would be plainly wrong
      double margin = 1e300;
      for (int k = 0; k <= 256; ++k)
        margin = std::min(margin, std::abs(test::power_value(a, test::rational(k, 256)).get_d()));
      clear_miss = margin > 1e-2 * scale;
    }
    for (RootFinder f : kAll) {
      SCOPED_TRACE(testing::Message() << name(f) << " N=" << N << " seed=" << seed << " case=" << c);
      RootOptions<double> tol_mode;
      tol_mode.tolerance = 1e-12;
      for (const RootOptions<double>& o : {tol_mode, RootOptions<double>{7, 0.0}, RootOptions<double>{3, 0.0}}) {
        const auto r = solve<N>(f, g, o);
        ASSERT_NE(r.status, RootStatus::kInvalid);
        if (r.hit()) {
          ASSERT_GE(r.s, 0.0);
          ASSERT_LE(r.s, 1.0);
        }
        if (has_sign_change) {
          ASSERT_TRUE(r.hit()) << "missed a sign change";
        }
        if (clear_miss && f != RootFinder::kMR07) { // MR07's hits are uncertified (mr07.h)
          ASSERT_FALSE(r.hit()) << "hit where |g| keeps a margin, s=" << r.s;
        }
        if (o.tolerance > 0 && well_posed && f != RootFinder::kMR07) {
          ASSERT_TRUE(r.hit());
          ASSERT_NEAR(r.s, r1->get_d(), 1e-9) << "not the first root";
        }
      }
      if (well_posed && f == RootFinder::kMR07) check_mr07_tolerance(g, r1->get_d());
    }
    (r1 ? hits : misses)++;
  }
  // The generator must exercise both outcomes, or the test proves little.
  EXPECT_GT(hits, cases / 5);
  EXPECT_GT(misses, cases / 20);
}

TEST(Roots, PropertiesDegree3) { property_test<3>(1000, 400); }
TEST(Roots, PropertiesDegree6) { property_test<6>(2000, 300); }
TEST(Roots, PropertiesDegree9) { property_test<9>(3000, 300); }

// Real composed cell polynomials (the renderer's inputs), float and double.
template <class T>
void composed_cells(std::uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> value(0.0, 255.0), coord(0.0, 1.0);
  int checked = 0;
  for (int c = 0; c < cases; ++c) {
    BSplineCell<3, double> cell{};
    for (auto& x : cell.c)
      for (auto& y : x)
        for (auto& z : y) z = std::round(value(rng));
    CellSegment<double> seg{};
    for (int a = 0; a < 3; ++a) {
      seg.u0[a] = coord(rng);
      seg.u1[a] = coord(rng);
    }
    const double iso = value(rng);
    const auto gd = compose_bernstein<Composition::kSB2>(cell, seg, iso);
    Bernstein<9, T> g{};
    for (int i = 0; i <= 9; ++i) g[i] = T(gd[i]);
    Bernstein<9, double> gr{};
    for (int i = 0; i <= 9; ++i) gr[i] = double(g[i]);
    const auto a = exact_power(gr);
    const test::ExactFirstRoot ref(a);
    const auto r1 = ref.find();
    if (!r1) continue;
    const Q eps(1, 100);
    if (ref.count(*r1 - eps, *r1 + eps) != 1) continue; // keep simple, separated first roots
    ++checked;
    check_mr07_tolerance(g, r1->get_d());
    // g is exact in T (the reference is its own root), so only the finder's arithmetic moves the
    // root: de Casteljau evaluates g within about 2·9·eps·Σ|g_i| (degree 9), which moves a simple
    // root by that over the slope |g'(s*)|; plus the tolerance on the finder's error estimate
    // (one iteration's step, so twice it for the error itself).
    std::vector<Q> derivative(a.size() - 1, Q(0));
    for (std::size_t i = 1; i < a.size(); ++i) derivative[i - 1] = a[i] * long(i);
    const double slope = std::abs(test::power_value(derivative, *r1).get_d());
    double sum = 0;
    for (int i = 0; i <= 9; ++i) sum += std::abs(double(g[i]));
    const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-12;
    const double allowed = 2 * tol + 2 * 9 * double(std::numeric_limits<T>::epsilon()) * sum / slope;
    for (RootFinder f : {RootFinder::kLR81, RootFinder::kRegulaFalsi, RootFinder::kSturm}) {
      RootOptions<T> o;
      o.tolerance = T(tol);
      const auto r = solve<9>(f, g, o);
      ASSERT_TRUE(r.hit()) << name(f) << " seed=" << seed << " case=" << c;
      EXPECT_NEAR(double(r.s), r1->get_d(), allowed) << name(f) << " seed=" << seed << " case=" << c;
    }
  }
  EXPECT_GT(checked, cases / 20); // measured: errors at most 0.24 (float) and 0.19 (double) of `allowed`
}

TEST(Roots, ComposedCellsDouble) { composed_cells<double>(4000, 1500); }
TEST(Roots, ComposedCellsFloat) { composed_cells<float>(5000, 1500); }

// ---- documented edge cases -------------------------------------------------------------------

TEST(Roots, NonFiniteCoefficientsAreInvalid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (RootFinder f : kAll) {
    EXPECT_EQ(solve<3>(f, Bernstein<3, double>{{1, nan, -1, 2}}, {}).status, RootStatus::kInvalid)
        << name(f);
    EXPECT_EQ(solve<3>(f, Bernstein<3, double>{{1, 2, inf, 2}}, {}).status, RootStatus::kInvalid)
        << name(f);
    EXPECT_EQ(solve<3>(f, Bernstein<3, double>{{-inf, 2, 3, 2}}, {}).status, RootStatus::kInvalid)
        << name(f);
  }
}

TEST(Roots, ConstantsAndEndpoints) {
  for (RootFinder f : kAll) {
    SCOPED_TRACE(name(f));
    EXPECT_FALSE(solve<3>(f, Bernstein<3, double>{{2, 2, 2, 2}}, {}).hit());
    const auto zero = solve<3>(f, Bernstein<3, double>{{0, 0, 0, 0}}, {}); // g ≡ 0
    EXPECT_TRUE(zero.hit());
    EXPECT_EQ(zero.s, 0.0);
    const auto at0 = solve<3>(f, Bernstein<3, double>{{0, 1, 2, 3}}, {});
    EXPECT_TRUE(at0.hit());
    EXPECT_EQ(at0.s, 0.0);
    RootOptions<double> o;
    o.tolerance = 1e-12;
    const auto at1 = solve<3>(f, Bernstein<3, double>{{3, 2, 1, 0}}, o);
    EXPECT_TRUE(at1.hit());
    EXPECT_NEAR(at1.s, 1.0, 1e-9);
  }
}

// (s - 1/2)^2 + c: c < 0 two roots, c = 0 a tangential contact, c > 0 none. A tangential contact
// may go either way (DESIGN §1); a clear gap must not hit, a clear crossing must.
TEST(Roots, TangentialContactIsDocumentedBehaviour) {
  for (RootFinder f : kAll) {
    SCOPED_TRACE(name(f));
    RootOptions<double> o;
    o.tolerance = 1e-12;
    auto poly = [](double c) { return to_bernstein(Power<2, double>{{0.25 + c, -1.0, 1.0}}); };
    const auto crossing = solve<2>(f, poly(-0.01), o);
    ASSERT_TRUE(crossing.hit());
    EXPECT_NEAR(crossing.s, 0.4, 1e-9);
    EXPECT_FALSE(solve<2>(f, poly(0.01), o).hit());
    const auto tangent = solve<2>(f, poly(0.0), o);
    if (tangent.hit()) {
      EXPECT_NEAR(tangent.s, 0.5, 1e-3);
    }
  }
  // Sturm counts distinct roots, so it finds the double root.
  RootOptions<double> o;
  o.tolerance = 1e-12;
  const auto sturm = find_first_root<RootFinder::kSturm>(
      to_bernstein(Power<2, double>{{0.25, -1.0, 1.0}}), o);
  EXPECT_TRUE(sturm.hit());
}

TEST(Roots, FirstOfSeveralRoots) {
  // roots at 0.1, 0.5, 0.9 with the middle lobe large: the first must be returned.
  const auto g = to_bernstein(Power<3, double>{{-0.045, 0.59, -1.5, 1.0}});
  for (RootFinder f : kAll) {
    RootOptions<double> o;
    o.tolerance = 1e-12;
    EXPECT_NEAR(solve<3>(f, g, o).s, 0.1, 1e-9) << name(f);
  }
}

// The budget bounds the iterations once the hit is certified (LR81/MR07 go on past it only to
// certify a bracket; this polynomial's is certified at once).
TEST(Roots, IterationBudgetIsRespected) {
  const auto g = to_bernstein(Power<3, double>{{-0.045, 0.59, -1.5, 1.0}});
  for (RootFinder f : kAll)
    for (int it = 0; it <= 7; ++it) EXPECT_LE(solve<3>(f, g, RootOptions<double>{it, 0.0}).iterations, it) << name(f);
}

TEST(Roots, IntervalsEmptyReversedAndMapped) {
  const auto g = to_bernstein(Power<1, double>{{-0.25, 1.0}}); // root at s = 1/4
  using F = std::integral_constant<RootFinder, RootFinder::kLR81>;
  const auto mapped = find_first_root_on<F::value>(g, 2.0, 6.0);
  ASSERT_TRUE(mapped.hit());
  EXPECT_NEAR(mapped.s, 3.0, 1e-12);
  EXPECT_EQ(find_first_root_on<F::value>(g, 6.0, 2.0).status, RootStatus::kInvalid);
  EXPECT_EQ(find_first_root_on<F::value>(g, 2.0, std::numeric_limits<double>::quiet_NaN()).status,
            RootStatus::kInvalid);
  EXPECT_EQ(find_first_root_on<F::value>(g, 2.0, 2.0).status, RootStatus::kMiss);
  const auto zero_at_start = to_bernstein(Power<1, double>{{0.0, 1.0}});
  EXPECT_TRUE(find_first_root_on<F::value>(zero_at_start, 2.0, 2.0).hit());
}

} // namespace
} // namespace waveiso
