// Composition (paper eq. 3, Table 1): every method equals the cell polynomial along the segment,
// exactly over Q, and within a stated rounding bound in float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "exact.h"
#include "waveiso/poly/compose.h"

namespace waveiso {
namespace {

using test::Q;

template <int D, class T>
struct Case {
  BSplineCell<D, T> cell;
  CellSegment<T> seg;
  T iso;
};

template <int D>
Case<D, double> random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(0.0, 255.0), coord(0.0, 1.0);
  Case<D, double> c{};
  for (auto& a : c.cell.c)
    for (auto& b : a)
      for (auto& x : b) x = std::round(value(rng)); // voxel-like integers
  for (int a = 0; a < 3; ++a) {
    c.seg.u0[a] = coord(rng);
    c.seg.u1[a] = coord(rng);
  }
  c.iso = value(rng);
  return c;
}

template <int D, class T, class U>
Case<D, T> convert(const Case<D, U>& in) {
  Case<D, T> out{};
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) out.cell.c[i][j][k] = T(in.cell.c[i][j][k]);
  for (int a = 0; a < 3; ++a) {
    out.seg.u0[a] = T(in.seg.u0[a]);
    out.seg.u1[a] = T(in.seg.u1[a]);
  }
  out.iso = T(in.iso);
  return out;
}

// The cell polynomial minus iso at s, times kCellScale3, independently of any composition.
template <int D>
Q direct(const Case<D, Q>& c, const Q& s) {
  const auto bern = to_bernstein(c.cell);
  Q u[3];
  for (int a = 0; a < 3; ++a) u[a] = c.seg.u0[a] + s * (c.seg.u1[a] - c.seg.u0[a]);
  return (evaluate_with_gradient(bern, u[0], u[1], u[2]).value - c.iso) * kCellScale3<D>;
}

template <Composition C, int D>
void check_exact(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int rep = 0; rep < 25; ++rep) {
    const auto qc = convert<D, Q>(random_case<D>(rng));
    const auto g = compose_bernstein<C>(qc.cell, qc.seg, qc.iso);
    const auto p = compose_power<C>(qc.cell, qc.seg, qc.iso);
    for (const Q& s : {Q(0), test::rational(1, 7), test::rational(1, 2), test::rational(5, 6), Q(1)}) {
      const Q ref = direct(qc, s);
      EXPECT_EQ(evaluate(g, s), ref) << "seed=" << seed << " rep=" << rep << " s=" << s;
      EXPECT_EQ(evaluate(p, s), ref) << "seed=" << seed << " rep=" << rep << " s=" << s;
    }
  }
}

template <Composition C>
void check_exact_all_degrees(std::uint64_t seed) {
  check_exact<C, 1>(seed);
  check_exact<C, 2>(seed + 1);
  check_exact<C, 3>(seed + 2);
}

TEST(Compose, NaiveIsExact) { check_exact_all_degrees<Composition::kNaive>(100); }
TEST(Compose, PowerFormIsExact) { check_exact_all_degrees<Composition::kPF>(200); }
TEST(Compose, SB0IsExact) { check_exact_all_degrees<Composition::kSB0>(300); }
TEST(Compose, SB1IsExact) { check_exact_all_degrees<Composition::kSB1>(400); }
TEST(Compose, SB2IsExact) { check_exact_all_degrees<Composition::kSB2>(500); }

// Rounding: every Bernstein coefficient of the float/double result is within
// bound = kGamma · eps · (largest |coefficient| the inputs can produce, kCellScale3 · 255)
// of the exact one. kGamma is generous (operation count of the longest path, ~ 3·(D+1)^3), since
// the claim tested is "no method loses precision catastrophically", not a tight error analysis;
// Table 1's MSE column (bench/) measures the actual differences.
template <Composition C, int D, class T>
void check_rounding(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double eps = std::numeric_limits<T>::epsilon();
  const double bound = 3.0 * (D + 1) * (D + 1) * (D + 1) * 8.0 * eps * kCellScale3<D> * 255.0;
  for (int rep = 0; rep < 200; ++rep) {
    const auto dc = random_case<D>(rng);
    const auto tc = convert<D, T>(dc);
    const auto qc = convert<D, Q>(convert<D, double>(tc)); // exact value of the rounded inputs
    const auto g = compose_bernstein<C>(tc.cell, tc.seg, tc.iso);
    const auto ref = compose_bernstein<C>(qc.cell, qc.seg, qc.iso);
    for (int m = 0; m <= 3 * D; ++m) {
      const double err = std::abs(Q(Q(static_cast<double>(g[m])) - ref[m]).get_d());
      ASSERT_LE(err, bound) << "seed=" << seed << " rep=" << rep << " m=" << m;
    }
  }
}

template <class T>
void check_rounding_all(std::uint64_t seed) {
  check_rounding<Composition::kNaive, 3, T>(seed);
  check_rounding<Composition::kPF, 3, T>(seed + 1);
  check_rounding<Composition::kSB0, 3, T>(seed + 2);
  check_rounding<Composition::kSB1, 3, T>(seed + 3);
  check_rounding<Composition::kSB2, 3, T>(seed + 4);
  check_rounding<Composition::kSB2, 2, T>(seed + 5);
  check_rounding<Composition::kSB2, 1, T>(seed + 6);
}

TEST(Compose, FloatRoundingIsBounded) { check_rounding_all<float>(600); }
TEST(Compose, DoubleRoundingIsBounded) { check_rounding_all<double>(700); }

// A segment of zero length (entry = exit) composes to a constant: the value at that point.
TEST(Compose, DegenerateSegmentIsConstant) {
  std::mt19937_64 rng(800);
  auto qc = convert<3, Q>(random_case<3>(rng));
  for (int a = 0; a < 3; ++a) qc.seg.u1[a] = qc.seg.u0[a];
  const auto g = compose_bernstein<Composition::kSB2>(qc.cell, qc.seg, qc.iso);
  for (int m = 0; m <= 9; ++m) EXPECT_EQ(g[m], direct(qc, Q(0)));
}

} // namespace
} // namespace waveiso
