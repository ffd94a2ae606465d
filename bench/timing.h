// Wall-clock timing for the benchmarks (STYLE B8): warm-up passes, then the median of several
// timed passes, the variants of one table taking turns. A pass runs a kernel over a whole pool of different inputs and stores every
// result, so that no two consecutive calls see the same data (branchy root finders are not
// flattered by a trained branch predictor) and the compiler cannot drop the work.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
#include <vector>

// A benchmark kernel (one pass over a pool of inputs) inlines everything it calls, whatever the
// size of its translation unit, as nvcc does for device code. Without it GCC stops inlining in a
// unit that holds many heavy instantiations, and a method's time then depends on what else the
// unit contains (measured: PF at D = 1 ran 18x slower beside the other methods' instantiations).
#if defined(__GNUC__)
#define WAVEISO_BENCH_KERNEL [[gnu::flatten, gnu::noinline]]
#else
#define WAVEISO_BENCH_KERNEL
#endif

namespace waveiso::bench {

// The compiler must assume that *p is read and that memory was changed (Google Benchmark's
// DoNotOptimize / ClobberMemory).
template <class T>
inline void do_not_optimize(const T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

struct TimingOptions {
  int warmup = 2;
  int repetitions = 11;
};

// Median wall time of one call of each pass, in nanoseconds. The passes run round-robin, one call
// of each per repetition, so that a slow spell of a shared machine hits all of them alike and
// their ratios, which the tables report, stay fair.
inline std::vector<double> median_pass_ns(const std::vector<std::function<void()>>& passes,
                                          const TimingOptions& opt) {
  using Clock = std::chrono::steady_clock;
  for (int w = 0; w < opt.warmup; ++w)
    for (const auto& pass : passes) pass();
  std::vector<std::vector<double>> ns(passes.size());
  for (int r = 0; r < opt.repetitions; ++r) {
    for (std::size_t p = 0; p < passes.size(); ++p) {
      const auto t0 = Clock::now();
      passes[p]();
      const auto t1 = Clock::now();
      ns[p].push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
  }
  std::vector<double> medians;
  for (auto& v : ns) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    medians.push_back(v[v.size() / 2]);
  }
  return medians;
}

} // namespace waveiso::bench
