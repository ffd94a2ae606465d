// Cell polynomials: the per-cell basis transforms (DESIGN §2) against the B-spline itself.
//
// The reference is the tensor-product spline F(x) = sum_i c_clamp(i) N_d(x - i) with the centred
// cardinal B-spline N_d from its recurrence (exact.h), summed over all coefficients: it knows
// nothing of cells, local coordinates or Bernstein forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "exact.h"
#include "waveiso/spline/cell.h"

namespace waveiso {
namespace {

using test::Q;

// A small anisotropic volume of random rationals, (nz, ny, nx) C order.
struct Volume {
  int nx, ny, nz;
  std::vector<Q> v;
  const Q& at(int i, int j, int k) const { // clamped (DESIGN §1: mode="nearest")
    i = std::clamp(i, 0, nx - 1);
    j = std::clamp(j, 0, ny - 1);
    k = std::clamp(k, 0, nz - 1);
    return v[(static_cast<size_t>(k) * ny + j) * nx + i];
  }
};

Volume random_volume(std::mt19937_64& rng, int nx, int ny, int nz) {
  std::uniform_int_distribution<int> num(0, 255);
  Volume vol{nx, ny, nz, {}};
  for (int n = 0; n < nx * ny * nz; ++n) vol.v.push_back(Q(num(rng)));
  return vol;
}

Q spline_reference(const Volume& vol, int d, const Q (&x)[3], int deriv_axis = -1) {
  // Every basis function whose support (width d+1 around its index) can reach x, with its
  // weight per axis (the tensor product separates).
  int lo[3];
  std::vector<Q> w[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::floor(x[a].get_d())) - (d + 1) / 2 - 1;
    for (int i = lo[a]; i <= lo[a] + d + 3; ++i) {
      const Q t = x[a] - i;
      w[a].push_back(a == deriv_axis ? test::cardinal_bspline_derivative(d, t)
                                     : test::cardinal_bspline(d, t));
    }
  }
  Q sum = 0;
  for (std::size_t k = 0; k < w[2].size(); ++k)
    for (std::size_t j = 0; j < w[1].size(); ++j)
      for (std::size_t i = 0; i < w[0].size(); ++i)
        if (w[0][i] != 0 && w[1][j] != 0 && w[2][k] != 0)
          sum += w[0][i] * w[1][j] * w[2][k] *
                 vol.at(lo[0] + int(i), lo[1] + int(j), lo[2] + int(k));
  return sum;
}

// Gather the cell of point x and its local coordinates, per DESIGN §1 / cell.h.
template <int D>
BSplineCell<D, Q> gather(const Volume& vol, const Q (&x)[3], Q (&u)[3]) {
  int first[3];
  const int n[3] = {vol.nx, vol.ny, vol.nz};
  for (int a = 0; a < 3; ++a) {
    const Q shifted = x[a] + test::rational(kCellShift<D> == 0.5 ? 1 : 0, 2);
    int i = static_cast<int>(std::floor(shifted.get_d()));
    if (D % 2 == 1) i = std::min(i, n[a] - 2); // x = n-1 belongs to the last cell [n-2, n-1]
    u[a] = shifted - i;
    first[a] = i + kFirstCoefficientOffset<D>;
  }
  BSplineCell<D, Q> cell{};
  for (int i = 0; i <= D; ++i)
    for (int j = 0; j <= D; ++j)
      for (int k = 0; k <= D; ++k) cell.c[i][j][k] = vol.at(first[0] + i, first[1] + j, first[2] + k);
  return cell;
}

template <int D>
void check_cells(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Volume vol = random_volume(rng, 7, 5, 4); // nx != ny != nz catches axis mix-ups
  std::uniform_int_distribution<int> frac(0, 64);
  for (int rep = 0; rep < 60; ++rep) {
    // points on a 1/64 lattice over the whole box, boundaries and knots included
    Q x[3] = {test::rational(frac(rng) * 6, 64), test::rational(frac(rng) * 4, 64), test::rational(frac(rng) * 3, 64)};
    Q u[3];
    const auto cell = gather<D>(vol, x, u);
    const auto bern = to_bernstein(cell);
    const auto r = evaluate_with_gradient(bern, u[0], u[1], u[2]);
    SCOPED_TRACE(testing::Message() << "D=" << D << " seed=" << seed << " x=(" << x[0] << ","
                                    << x[1] << "," << x[2] << ")");
    EXPECT_EQ(r.value, spline_reference(vol, D, x));
    EXPECT_EQ(evaluate(cell, u[0], u[1], u[2]), r.value);
    const auto direct = evaluate_with_gradient(cell, u[0], u[1], u[2]); // from the B-spline basis
    EXPECT_EQ(direct.value, r.value);
    for (int a = 0; a < 3; ++a) {
      // For D = 1 the derivative jumps at integer coordinates (knots): one-sided values differ.
      if (D == 1 && x[a].get_den() == 1) continue;
      EXPECT_EQ(r.gradient[a], spline_reference(vol, D, x, a)) << a;
      EXPECT_EQ(direct.gradient[a], r.gradient[a]) << a;
    }

    // The fast scaled transforms are kCellScale3 times the exact ones, in their own bases.
    const auto sb = to_scaled_bernstein(cell);
    const auto pw = to_power(cell);
    Q pv = 0;
    for (int i = 0; i <= D; ++i)
      for (int j = 0; j <= D; ++j)
        for (int k = 0; k <= D; ++k) {
          const Q expect = bern.c[i][j][k] * binomial(D, i) * binomial(D, j) * binomial(D, k) *
                           kCellScale3<D>;
          EXPECT_EQ(sb.c[i][j][k], expect);
          pv += pw.c[i][j][k] * test::power(u[0], i) * test::power(u[1], j) * test::power(u[2], k);
        }
    EXPECT_EQ(pv, r.value * kCellScale3<D>);
  }
}

TEST(Cell, LinearMatchesTheBSpline) { check_cells<1>(test::test_seed() + 10); }
TEST(Cell, QuadraticMatchesTheBSpline) { check_cells<2>(test::test_seed() + 11); }
TEST(Cell, CubicMatchesTheBSpline) { check_cells<3>(test::test_seed() + 12); }

// The table of DESIGN §2, literally.
TEST(Cell, DesignTableOfBernsteinCoefficients) {
  const Q c[4] = {Q(3), Q(-5), Q(7), Q(11)};
  {
    const Q in[2] = {c[0], c[1]};
    Q b[2];
    bspline_to_bernstein_1d<1>(in, b);
    EXPECT_EQ(b[0], c[0]);
    EXPECT_EQ(b[1], c[1]);
  }
  {
    const Q in[3] = {c[0], c[1], c[2]};
    Q b[3];
    bspline_to_bernstein_1d<2>(in, b);
    EXPECT_EQ(b[0], (c[0] + c[1]) / 2);
    EXPECT_EQ(b[1], c[1]);
    EXPECT_EQ(b[2], (c[1] + c[2]) / 2);
  }
  {
    Q b[4];
    bspline_to_bernstein_1d<3>(c, b);
    EXPECT_EQ(b[0], (c[0] + 4 * c[1] + c[2]) / 6);
    EXPECT_EQ(b[1], (2 * c[1] + c[2]) / 3);
    EXPECT_EQ(b[2], (c[1] + 2 * c[2]) / 3);
    EXPECT_EQ(b[3], (c[1] + 4 * c[2] + c[3]) / 6);
  }
}

} // namespace
} // namespace waveiso
