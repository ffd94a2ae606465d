// Table 1, MSE: float32 results against the exact composition of the same float inputs, compared
// as standard Bernstein coefficients (what the root finders take), relative to the reference's
// largest coefficient (ErrorStats).
#include "compose_bench.h"
#include "convert.h"

namespace waveiso::bench {
namespace {

const auto kToExact = [](float x) { return to_exact(x); };

// The float result converted exactly, then taken to Bernstein form exactly: the error compared is
// that of the float coefficients the method produced, in whatever basis it produced them.
template <class Poly>
auto exact_bernstein(const Poly& p) {
  return as_bernstein(map_poly<Exact>(p, kToExact));
}

// Composition alone: each method gets the float cell in its own basis, the reference composes
// exactly those float values. The exact result does not depend on the method, so one exact
// composer per basis (PF for power form, SB2 for scaled Bernstein) serves all.
template <int D>
void composition_errors(const CellSample<D>& s, Results& res, ErrorStats MethodResult::*which) {
  const auto seg_x = map_segment<Exact>(s.seg, kToExact);
  const PowerCell<D, float> pf = to_power(s.cell);
  const ScaledBernsteinCell<D, float> sb = to_scaled_bernstein(s.cell);
  const auto ref_pf = as_bernstein(compose_power_form(map_cell<Exact>(pf, kToExact), seg_x));
  const auto ref_sb =
      as_bernstein(compose_scaled_bernstein<2>(map_cell<Exact>(sb, kToExact), seg_x));
  for_each_method([&]<Composition C>() {
    if constexpr (is_power_form(C))
      (res[index_of(C)].*which).add(exact_bernstein(compose_only<C>(pf, s.seg)), ref_pf);
    else (res[index_of(C)].*which).add(exact_bernstein(compose_only<C>(sb, s.seg)), ref_sb);
  });
}

// The whole float path from B-spline coefficients (transform, compose, to Bernstein) against the
// exact polynomial. `check` also composes the reference a second way (PF instead of SB2); the two
// must agree (exactly with GMP, to rounding with long double), which validates the reference.
template <int D>
bool pipeline_errors(const CellSample<D>& s, Results& res, bool check) {
  const auto cell_x = map_cell<Exact>(s.cell, kToExact);
  const auto seg_x = map_segment<Exact>(s.seg, kToExact);
  const auto ref = compose_bernstein<Composition::kSB2>(cell_x, seg_x, Exact(0));
  if (check) {
    ErrorStats diff;
    diff.add(compose_bernstein<Composition::kPF>(cell_x, seg_x, Exact(0)), ref);
    if (!(diff.max_abs < 1e-15)) return false;
  }
  for_each_method([&]<Composition C>() {
    res[index_of(C)].err_pipeline.add(
        map_poly<Exact>(compose_bernstein<C>(s.cell, s.seg, 0.0f), kToExact), ref);
  });
  return true;
}

// Random polynomial data: B-spline coefficients uniform in [-1, 1], random segments.
template <int D>
CellSample<D> random_sample(Rng& rng) {
  CellSample<D> s{};
  for (auto& plane : s.cell.c)
    for (auto& line : plane)
      for (float& c : line) c = static_cast<float>(rng.uniform(-1.0, 1.0));
  s.seg = random_segment(rng);
  return s;
}

} // namespace

template <int D>
bool measure_errors(const std::vector<CellSample<D>>& pool, std::size_t cases, Rng& rng,
                    Results& res) {
  constexpr std::size_t kSelfChecks = 20;
  for (std::size_t i = 0; i < cases && i < pool.size(); ++i) {
    composition_errors<D>(random_sample<D>(rng), res, &MethodResult::err_random);
    composition_errors<D>(pool[i], res, &MethodResult::err_volume);
    if (!pipeline_errors<D>(pool[i], res, i < kSelfChecks)) return false;
  }
  return true;
}

template bool measure_errors<1>(const std::vector<CellSample<1>>&, std::size_t, Rng&, Results&);
template bool measure_errors<2>(const std::vector<CellSample<2>>&, std::size_t, Rng&, Results&);
template bool measure_errors<3>(const std::vector<CellSample<3>>&, std::size_t, Rng&, Results&);

} // namespace waveiso::bench
