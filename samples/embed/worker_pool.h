// WorkerPool: a host's job system reduced to what anima::update_batch needs (batch.h), for
// anima-embed and anima-bench. Persistent workers take fixed-size chunks of [0, count) from an
// atomic counter; the calling thread works too. Not part of the runtime: Anima starts no threads.
#pragma once

#include <algorithm>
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
  explicit WorkerPool(int threads) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work_loop(); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs body(begin, end) over chunks of [0, count) on every thread; returns when all are done.
  // A batch of one chunk runs on the calling thread alone (no hand-off to pay for).
  template <class Body>
  void operator()(size_t count, Body&& body) {
    if (workers_.empty() || count <= kChunk) return body(size_t(0), count);
    job_ = {count, &body, [](void* b, size_t begin, size_t end) { (*static_cast<Body*>(b))(begin, end); }};
    next_.store(0, std::memory_order_relaxed);
    busy_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    run_chunks();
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
  static constexpr size_t kChunk = 32;
  static constexpr int kSpins = 20000;  // about a millisecond of polling before a worker sleeps

  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  void run_chunks() {
    for (;;) {
      const size_t begin = next_.fetch_add(kChunk);
      if (begin >= job_.count) return;
      job_.call(job_.body, begin, std::min(job_.count, begin + kChunk));
    }
  }
  void work_loop() {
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
      run_chunks();
      busy_.fetch_sub(1, std::memory_order_release);
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  Job job_;
  std::atomic<size_t> next_{0};
  std::atomic<int> busy_{0};
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace embed
