#include "thread_pool.h"

#include <utility>

namespace waveiso {

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());
  if (threads <= 0) threads = 1;
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::parallel_for(int n, const std::function<void(int)>& task) {
  if (n <= 0) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    n_ = n;
    next_.store(0);
    ++job_;
  }
  wake_.notify_all();
  run(task, n);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    task_ = nullptr;
    error = std::exchange(error_, nullptr);
  }
  if (error) std::rethrow_exception(error);
}

void ThreadPool::run(const std::function<void(int)>& task, int n) {
  try {
    for (int i; (i = next_.fetch_add(1)) < n;) task(i);
  } catch (...) {
    next_.store(n); // hand out no more indices
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::work() {
  unsigned long long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [&] { return stop_ || (job_ != seen && task_ != nullptr); });
    if (stop_) return;
    seen = job_;
    ++busy_;
    const std::function<void(int)>* task = task_;
    const int n = n_;
    lock.unlock();
    run(*task, n);
    lock.lock();
    if (--busy_ == 0) done_.notify_all();
  }
}

} // namespace waveiso
