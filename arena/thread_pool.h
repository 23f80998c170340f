// A small persistent thread pool for data-parallel loops over worlds. The calling thread takes
// part, so a pool of 1 runs inline. Work is split into contiguous chunks by index, so which
// thread runs which world never changes a result. No allocation per call.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace uavarena {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(ctx, begin, end) on disjoint chunks covering [0, n), and waits for all.
  void parallel_for(int n, void (*fn)(void*, int, int), void* ctx);

  template <typename F>
  void parallel_for(int n, F& f) {
    parallel_for(
        n, [](void* c, int b, int e) { (*static_cast<F*>(c))(b, e); }, &f);
  }

 private:
  void worker_loop(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::atomic<long long> generation_{0};
  std::atomic<int> pending_{0};
  bool stop_ = false;
  int n_ = 0;
  void (*fn_)(void*, int, int) = nullptr;
  void* ctx_ = nullptr;
};

}  // namespace uavarena
