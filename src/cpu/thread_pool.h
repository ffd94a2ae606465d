// A fixed set of worker threads that run parallel_for(n, task): task(i) for every i in [0, n),
// handed out one index at a time (dynamic load balance: screen tiles differ a lot in cost).
// The calling thread works too. Results never depend on the thread count: every index is
// computed the same way, whoever runs it. A task that throws ends the handing out of indices;
// parallel_for rethrows the first exception once no thread runs the task any more (it and
// what it captures outlive every call of it), and the pool stays usable.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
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
  // task(i) for the indices this thread draws, keeping the job's first exception in error_.
  void run(const std::function<void(int)>& task, int n);
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* task_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;              // workers inside the current job
  unsigned long long job_ = 0; // job counter: a worker joins each job once
  bool stop_ = false;
  std::exception_ptr error_; // the current job's first exception
};

} // namespace waveiso
