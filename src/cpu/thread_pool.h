// A fixed set of worker threads that run parallel_for(n, task): task(i) for every i in [0, n),
// handed out one index at a time (dynamic load balance: screen tiles differ a lot in cost).
// The calling thread works too. Results never depend on the thread count: every index is
// computed the same way, whoever runs it.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace waveiso {

class ThreadPool {
 public:
  explicit ThreadPool(int threads); // total threads including the caller; <= 0: all cores
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void parallel_for(int n, const std::function<void(int)>& task);

 private:
  void work();
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* task_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;              // workers inside the current job
  unsigned long long job_ = 0; // job counter: a worker joins each job once
  bool stop_ = false;
};

} // namespace waveiso
