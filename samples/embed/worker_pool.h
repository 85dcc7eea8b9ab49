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
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  template <class Body>
  void operator()(size_t count, Body&& body) {
    if (workers_.empty()) return body(size_t(0), count);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = {count, &body, [](void* b, size_t begin, size_t end) { (*static_cast<Body*>(b))(begin, end); }};
      next_.store(0);
      busy_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    wake_.notify_all();
    run_chunks();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
  }

 private:
  struct Job {
    size_t count = 0;
    void* body = nullptr;
    void (*call)(void*, size_t, size_t) = nullptr;
  };
  static constexpr size_t kChunk = 32;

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
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      run_chunks();
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  Job job_;
  std::atomic<size_t> next_{0};
  int busy_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace embed
