#include "arena/thread_pool.h"

#include <chrono>

namespace uavarena {
namespace {

// Workers and the caller spin this long on the atomics before blocking: a step of 64 worlds
// takes about 100 us, and waking a thread through a futex costs a sizeable share of that.
constexpr auto kSpin = std::chrono::microseconds(200);

}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    ++generation_;
  }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::parallel_for(int n, void (*fn)(void*, int, int), void* ctx) {
  if (workers_.empty() || n <= 1) {
    if (n > 0) fn(ctx, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n_ = n;
    fn_ = fn;
    ctx_ = ctx;
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();
  int t = threads();
  fn(ctx, 0, n / t);
  auto deadline = std::chrono::steady_clock::now() + kSpin;
  while (pending_.load(std::memory_order_acquire) != 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_cv_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
      break;
    }
  }
}

void ThreadPool::worker_loop(int index) {
  long long seen = 0;
  for (;;) {
    // Spin for a new generation first; block only when none comes soon.
    auto deadline = std::chrono::steady_clock::now() + kSpin;
    while (generation_.load(std::memory_order_acquire) == seen &&
           std::chrono::steady_clock::now() < deadline) {
    }
    int n;
    void (*fn)(void*, int, int);
    void* ctx;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_.load() != seen; });
      if (stop_) return;
      seen = generation_.load();
      n = n_;
      fn = fn_;
      ctx = ctx_;
    }
    int t = threads();
    int begin = static_cast<int>(static_cast<long long>(n) * index / t);
    int end = static_cast<int>(static_cast<long long>(n) * (index + 1) / t);
    if (begin < end) fn(ctx, begin, end);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_cv_.notify_one();
    }
  }
}

}  // namespace uavarena
