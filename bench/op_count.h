// An operation-counting scalar: hardware-independent operation counts for Table 1 (DESIGN §7,
// STYLE B8). Instantiate any core template with T = Counted and read the tally.
//
// Counted carries a double, so data-dependent branches take their real paths, and tallies every
// arithmetic operation it performs. It folds what any optimising compiler folds, so that a count
// measures a method's arithmetic rather than the layout of its code:
//   * an operation on literals only (values made from a C++ number: T(6), T(1) / T(binomial(..)))
//     is constant-folded: free, and its result is again a literal;
//   * x * 1, 1 * x, x / 1, x + 0, 0 + x, x - 0 are free (they are the first writes into
//     zero-initialised accumulators, or unit weights);
//   * negation is free: a sign flip folds into the consuming instruction (an operand modifier on
//     GPUs, a sign-bit xor or a fused subtract on CPUs).
// Subtraction counts as an addition, as in the paper's table. Data enters through
// Counted::input(), which is never a literal. Not thread-safe: the tally is one global.
#pragma once

#include <compare>
#include <cstdint>
#include <type_traits>

namespace waveiso::bench {

struct OpTally {
  std::int64_t add = 0; // additions and subtractions
  std::int64_t mul = 0;
  std::int64_t div = 0;
  std::int64_t cmp = 0;
};

class Counted {
public:
  constexpr Counted() = default; // a literal 0, like a value-initialised double

  template <class A>
  requires std::is_arithmetic_v<A>
  constexpr Counted(A literal) : m_value(static_cast<double>(literal)) {} // implicit, as for double

  static Counted input(double value) { return Counted(value, false); }

  double value() const { return m_value; }

  static OpTally& tally() {
    static OpTally t;
    return t;
  }

  friend Counted operator+(const Counted& a, const Counted& b) {
    if (a.is_literal(0.0)) return b;
    if (b.is_literal(0.0)) return a;
    return counted(a, b, a.m_value + b.m_value, tally().add);
  }
  friend Counted operator-(const Counted& a, const Counted& b) {
    if (b.is_literal(0.0)) return a;
    if (a.is_literal(0.0)) return -b;
    return counted(a, b, a.m_value - b.m_value, tally().add);
  }
  friend Counted operator*(const Counted& a, const Counted& b) {
    if (a.is_literal(1.0)) return b;
    if (b.is_literal(1.0)) return a;
    return counted(a, b, a.m_value * b.m_value, tally().mul);
  }
  friend Counted operator/(const Counted& a, const Counted& b) {
    if (b.is_literal(1.0)) return a;
    return counted(a, b, a.m_value / b.m_value, tally().div);
  }
  friend Counted operator-(const Counted& a) { return Counted(-a.m_value, a.m_literal); }

  friend std::partial_ordering operator<=>(const Counted& a, const Counted& b) {
    if (!(a.m_literal && b.m_literal)) ++tally().cmp;
    return a.m_value <=> b.m_value;
  }
  friend bool operator==(const Counted& a, const Counted& b) {
    if (!(a.m_literal && b.m_literal)) ++tally().cmp;
    return a.m_value == b.m_value;
  }

private:
  constexpr Counted(double value, bool literal) : m_value(value), m_literal(literal) {}

  bool is_literal(double v) const { return m_literal && m_value == v; }

  static Counted counted(const Counted& a, const Counted& b, double value, std::int64_t& counter) {
    const bool literal = a.m_literal && b.m_literal;
    if (!literal) ++counter;
    return Counted(value, literal);
  }

  double m_value = 0.0;
  bool m_literal = true;
};

// The operations that f() performs, with the global tally reset before and restored after.
template <class F>
OpTally count_ops(F&& f) {
  const OpTally saved = Counted::tally();
  Counted::tally() = {};
  f();
  const OpTally counted = Counted::tally();
  Counted::tally() = saved;
  return counted;
}

} // namespace waveiso::bench
