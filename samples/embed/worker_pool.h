// WorkerPool: a host's job system reduced to what anima::update_batch needs (batch.h), for
// anima-embed and anima-bench. [0, count) is split into one contiguous range per thread, the
// same every call, so each thread keeps updating the same characters and their state stays in
// its core's caches (handing out small chunks first-come first-served moved every character's
// state between cores from frame to frame: two threads were 1.2-1.7x one instead of about 2x).
// The calling thread takes the first range. Not part of the runtime: Anima starts no threads.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace embed {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) : threads_(threads > 1 ? threads : 1) {
    workers_.reserve(static_cast<size_t>(threads > 1 ? threads - 1 : 0));
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work_loop(static_cast<size_t>(i)); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  int threads() const { return threads_; }

  // Runs body(begin, end) over one range of [0, count) per thread; returns when all are done.
  // A batch smaller than kMinPerThread per thread runs on the calling thread alone.
  template <class Body>
  void operator()(size_t count, Body&& body) {
    if (workers_.empty() || count < kMinPerThread * static_cast<size_t>(threads())) {
      return body(size_t(0), count);
    }
    job_ = {count, &body, [](void* b, size_t begin, size_t end) { (*static_cast<Body*>(b))(begin, end); }};
    busy_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    run_range(0);
    // Every worker checks in once per job (so job_ is never rewritten under a late one); the
    // wait is short, so it spins.
    while (busy_.load(std::memory_order_acquire) != 0) pause();
  }

 private:
  struct Job {
    size_t count = 0;
    void* body = nullptr;
    void (*call)(void*, size_t, size_t) = nullptr;
  };
  static constexpr size_t kMinPerThread = 16;
  static constexpr int kSpins = 20000;  // about a millisecond of polling before a worker sleeps

  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  // Range `index` of threads() equal ranges of the job.
  void run_range(size_t index) {
    const size_t t = static_cast<size_t>(threads());
    const size_t begin = job_.count * index / t, end = job_.count * (index + 1) / t;
    if (begin < end) job_.call(job_.body, begin, end);
  }
  void work_loop(size_t index) {
    uint64_t seen = 0;
    for (;;) {
      // Poll for the next job for a while (back-to-back batches), then sleep until woken.
      int spins = 0;
      while (generation_.load(std::memory_order_acquire) == seen && !stop_.load()) {
        if (++spins < kSpins) {
          pause();
          continue;
        }
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
      }
      if (stop_.load()) return;
      seen = generation_.load(std::memory_order_acquire);
      run_range(index);
      busy_.fetch_sub(1, std::memory_order_release);
    }
  }

  const int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  Job job_;
  std::atomic<int> busy_{0};
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace embed
