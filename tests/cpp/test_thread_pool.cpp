// The CPU backend's thread pool (src/cpu/thread_pool.h): every index once, and a task that
// throws reaches the caller only after every thread has left it.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "../../src/cpu/thread_pool.h"

namespace waveiso {
namespace {

TEST(ThreadPool, RunsEveryIndexOnce) {
  for (int threads : {1, 2, 5}) {
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> runs(1000);
    pool.parallel_for(int(runs.size()), [&](int i) { runs[std::size_t(i)].fetch_add(1); });
    for (const auto& r : runs) ASSERT_EQ(r.load(), 1) << threads << " threads";
  }
}

TEST(ThreadPool, AThrowingTaskReachesTheCallerAndThePoolGoesOn) {
  ThreadPool pool(4);
  for (int round = 0; round < 20; ++round) {
    std::atomic<int> inside{0}, after{0};
    try {
      pool.parallel_for(400, [&](int i) {
        inside.fetch_add(1);
        if (i % 97 == 13) { // several indices throw; the first to do so is rethrown
          inside.fetch_sub(1);
          throw std::runtime_error("task " + std::to_string(i));
        }
        volatile double x = 0; // some work, so that the threads overlap
        for (int k = 0; k < 2000; ++k) x = x + k;
        inside.fetch_sub(1);
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("task ", 0), 0u);
      EXPECT_EQ(inside.load(), 0) << "a thread still runs the task"; // its captures are about to go
    }
    pool.parallel_for(100, [&](int) { after.fetch_add(1); });
    EXPECT_EQ(after.load(), 100);
  }
}

} // namespace
} // namespace waveiso
