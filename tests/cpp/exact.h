// Independent exact references for the tests, in GMP rationals (mpq_class).
//
// Nothing here uses waveiso's own algorithms: Bernstein polynomials are evaluated from their
// definition, B-splines by the Cox–de Boor-style convolution recurrence, and first roots by an
// exact Sturm sequence with bisection. Doubles convert to mpq exactly, so a reference computed
// from the doubles a finder was given is exact for that input.
#pragma once

#include <gmpxx.h>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace waveiso::test {

using Q = mpq_class;

// mpq_class(num, den) is not reduced by GMP, and arithmetic on unreduced values is undefined:
// build every fraction through here.
inline Q rational(long num, long den) {
  Q r(num, den);
  r.canonicalize();
  return r;
}

inline Q binom_q(int n, int k) {
  Q r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

inline Q power(const Q& x, int e) {
  Q r = 1;
  for (int i = 0; i < e; ++i) r *= x;
  return r;
}

// p(s) = sum_k b_k C(N,k) (1-s)^(N-k) s^k, straight from the definition.
inline Q bernstein_value(const std::vector<Q>& b, const Q& s) {
  const int n = static_cast<int>(b.size()) - 1;
  Q r = 0;
  for (int k = 0; k <= n; ++k) r += b[k] * binom_q(n, k) * power(1 - s, n - k) * power(s, k);
  return r;
}

// Power-form coefficients of a Bernstein polynomial, by expanding the definition.
inline std::vector<Q> bernstein_to_power_exact(const std::vector<Q>& b) {
  const int n = static_cast<int>(b.size()) - 1;
  std::vector<Q> a(n + 1, Q(0));
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n - k; ++j) // (1-s)^(n-k) = sum_j C(n-k,j) (-s)^j
      a[k + j] += b[k] * binom_q(n, k) * binom_q(n - k, j) * ((j % 2) ? -1 : 1);
  return a;
}

inline Q power_value(const std::vector<Q>& a, const Q& s) {
  Q r = 0;
  for (int i = static_cast<int>(a.size()) - 1; i >= 0; --i) r = r * s + a[i];
  return r;
}

// Centred cardinal B-spline of degree d at x: N_0 = indicator of [-1/2, 1/2), and
// N_d(x) = ((x + (d+1)/2) N_{d-1}(x + 1/2) + ((d+1)/2 - x) N_{d-1}(x - 1/2)) / d.
inline Q cardinal_bspline(int d, const Q& x) {
  if (d == 0) return (x >= Q(-1, 2) && x < Q(1, 2)) ? Q(1) : Q(0);
  const Q h = rational(d + 1, 2);
  return ((x + h) * cardinal_bspline(d - 1, x + Q(1, 2)) +
          (h - x) * cardinal_bspline(d - 1, x - Q(1, 2))) / d;
}

// N_d'(x) = N_{d-1}(x + 1/2) - N_{d-1}(x - 1/2).
inline Q cardinal_bspline_derivative(int d, const Q& x) {
  return cardinal_bspline(d - 1, x + Q(1, 2)) - cardinal_bspline(d - 1, x - Q(1, 2));
}

// Exact first root in [0, 1] by a Sturm sequence over Q and bisection to width 2^-bits.
// Returns nullopt when the polynomial has no root in [0, 1]; for the zero polynomial, 0.
class ExactFirstRoot {
 public:
  explicit ExactFirstRoot(std::vector<Q> a) { // power-form coefficients
    trim(a);
    if (a.empty()) { zero_ = true; return; }
    seq_.push_back(a);
    if (a.size() == 1) return;
    std::vector<Q> d(a.size() - 1);
    for (size_t i = 1; i < a.size(); ++i) d[i - 1] = a[i] * static_cast<long>(i);
    trim(d);
    seq_.push_back(d);
    while (seq_.back().size() > 1) {
      std::vector<Q> r = seq_[seq_.size() - 2];
      const std::vector<Q>& b = seq_.back();
      while (r.size() >= b.size()) {
        const Q f = r.back() / b.back();
        const size_t off = r.size() - b.size();
        for (size_t i = 0; i < b.size(); ++i) r[off + i] -= f * b[i];
        r.pop_back(); // exactly zero now
        trim(r);
      }
      if (r.empty()) break;
      for (Q& c : r) c = -c;
      seq_.push_back(r);
    }
  }

  std::optional<Q> find(int bits = 60) const {
    if (zero_) return Q(0);
    if (power_value(seq_[0], 0) == 0) return Q(0);
    Q lo = 0, hi = 1;
    int v_lo = changes(lo);
    if (v_lo - changes(hi) <= 0) return std::nullopt; // distinct roots in (0, 1]
    for (int i = 0; i < bits; ++i) {
      Q mid = (lo + hi) / 2;
      const int v_mid = changes(mid);
      if (v_lo - v_mid > 0) hi = mid;
      else { lo = mid; v_lo = v_mid; }
    }
    return (lo + hi) / 2;
  }

  // Number of distinct roots in (a, b].
  int count(const Q& a, const Q& b) const { return zero_ ? 1 : changes(a) - changes(b); }

 private:
  static void trim(std::vector<Q>& a) { while (!a.empty() && a.back() == 0) a.pop_back(); }
  int changes(const Q& x) const {
    int n = 0, last = 0;
    for (const auto& p : seq_) {
      const int s = sgn(power_value(p, x));
      if (s != 0) { if (last != 0 && s != last) ++n; last = s; }
    }
    return n;
  }
  std::vector<std::vector<Q>> seq_;
  bool zero_ = false;
};

// Seeded generator; tests print the seed of a failing case so it can be replayed.
inline std::uint64_t test_seed() { return 20261213u; }

} // namespace waveiso::test
