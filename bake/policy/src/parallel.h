// parallel_for of the policy bake's translation units (value iteration, the expansion fit).
#pragma once

#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

namespace anima::bake::policy {

// Calls body(begin, end) on `threads` contiguous ranges of [0, n).
template <class Body>
void parallel_for(int n, int threads, const Body& body) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    body(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    const int b = int(int64_t(n) * t / threads), e = int(int64_t(n) * (t + 1) / threads);
    pool.emplace_back([&body, b, e] { body(b, e); });
  }
  for (std::thread& th : pool) th.join();
}

}  // namespace anima::bake::policy
