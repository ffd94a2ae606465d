// Polynomial bases, conversion, convolution, evaluation and subdivision, checked exactly over Q.
#include <gtest/gtest.h>

#include <random>

#include "exact.h"
#include "waveiso/poly/polynomial.h"

namespace waveiso {
namespace {

using test::Q;

template <int N>
Bernstein<N, Q> random_bernstein(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> num(-1000, 1000), den(1, 97);
  Bernstein<N, Q> b{};
  for (int i = 0; i <= N; ++i) b[i] = test::rational(num(rng), den(rng));
  return b;
}

template <int N>
std::vector<Q> as_vector(const Bernstein<N, Q>& b) {
  return std::vector<Q>(b.c, b.c + N + 1);
}

template <int N>
void check_basis_changes(std::mt19937_64& rng) {
  const auto b = random_bernstein<N>(rng);
  const auto a = to_power(b);
  const auto exact = test::bernstein_to_power_exact(as_vector(b));
  for (int i = 0; i <= N; ++i) EXPECT_EQ(a[i], exact[i]) << "N=" << N << " i=" << i;
  const auto back = to_bernstein(a);
  for (int i = 0; i <= N; ++i) EXPECT_EQ(back[i], b[i]);
  const auto unscaled = unscale(scale(b));
  for (int i = 0; i <= N; ++i) EXPECT_EQ(unscaled[i], b[i]);
  for (const Q& s : {Q(0), test::rational(1, 3), test::rational(5, 7), Q(1), test::rational(-1, 2), test::rational(3, 2)}) {
    const Q v = test::bernstein_value(as_vector(b), s);
    EXPECT_EQ(evaluate(b, s), v);
    EXPECT_EQ(evaluate(a, s), v);
  }
}

TEST(Polynomial, BasisChangesAreExact) {
  std::mt19937_64 rng(test::test_seed());
  for (int rep = 0; rep < 20; ++rep) {
    check_basis_changes<1>(rng);
    check_basis_changes<3>(rng);
    check_basis_changes<6>(rng);
    check_basis_changes<9>(rng);
  }
}

TEST(Polynomial, ScaledConvolutionIsTheProduct) {
  std::mt19937_64 rng(test::test_seed() + 1);
  for (int rep = 0; rep < 20; ++rep) {
    const auto a = random_bernstein<3>(rng);
    const auto b = random_bernstein<6>(rng);
    const auto ab = unscale(convolve(scale(a), scale(b)));
    const auto pa = to_power(a);
    const auto pb = to_power(b);
    const auto pab = convolve(pa, pb);
    for (const Q& s : {Q(0), test::rational(2, 9), test::rational(1, 2), Q(1)}) {
      const Q expected = evaluate(a, s) * evaluate(b, s);
      EXPECT_EQ(evaluate(ab, s), expected);
      EXPECT_EQ(evaluate(pab, s), expected);
    }
  }
}

TEST(Polynomial, SplitReparametrisesBothHalves) {
  std::mt19937_64 rng(test::test_seed() + 2);
  const auto b = random_bernstein<9>(rng);
  const Q t(3, 10);
  Bernstein<9, Q> left{}, right{};
  split(b, t, left, right);
  for (const Q& u : {Q(0), test::rational(1, 4), test::rational(2, 3), Q(1)}) {
    EXPECT_EQ(evaluate(left, u), evaluate(b, Q(t * u)));
    EXPECT_EQ(evaluate(right, u), evaluate(b, Q(t + (1 - t) * u)));
  }
  const auto r = restrict_right(b, t);
  for (int i = 0; i <= 9; ++i) EXPECT_EQ(r[i], right[i]);
}

// restrict_to(b, a, c) is b on [a, c], reparametrised to [0, 1], exactly; also where it skips a
// split (a = 0, c = 1) and on a degenerate interval.
TEST(Polynomial, RestrictToReparametrisesTheInterval) {
  std::mt19937_64 rng(test::test_seed() + 3);
  const auto b = random_bernstein<9>(rng);
  const Q intervals[][2] = {{test::rational(1, 5), test::rational(5, 7)}, {Q(0), test::rational(2, 3)},
                            {test::rational(3, 8), Q(1)}, {Q(0), Q(1)}, {test::rational(1, 2), test::rational(1, 2)}};
  for (const auto& [a, c] : intervals) {
    const auto r = restrict_to(b, a, c);
    for (int k = 0; k <= 10; ++k) { // 11 points determine the degree-9 polynomial
      const Q u = test::rational(k, 10);
      EXPECT_EQ(evaluate(r, u), evaluate(b, Q(a + (c - a) * u))) << "[" << a << ", " << c << "] at " << u;
    }
  }
}

TEST(Polynomial, DerivativeFromTheLastDeCasteljauStep) {
  std::mt19937_64 rng(test::test_seed() + 3);
  const auto b = random_bernstein<6>(rng);
  const auto a = to_power(b);
  for (const Q& s : {Q(0), test::rational(1, 5), test::rational(4, 5), Q(1)}) {
    Q da = 0; // derivative of the power form, term by term
    for (int i = 6; i >= 1; --i) da = da * s + a[i] * i;
    const auto vd = evaluate_with_derivative(b, s);
    EXPECT_EQ(vd.value, evaluate(a, s));
    EXPECT_EQ(vd.derivative, da);
  }
}

TEST(Polynomial, BinomialConstants) {
  static_assert(binomial(6, 3) == 20 && binomial(9, 0) == 1 && binomial(5, 7) == 0);
  for (int n = 0; n <= 18; ++n)
    for (int k = 0; k <= n; ++k) EXPECT_EQ(Q(binomial(n, k)), test::binom_q(n, k));
}

} // namespace
} // namespace waveiso
