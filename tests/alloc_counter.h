// Counts calls of the global operator new, so that per-frame APIs can be shown allocation-free.
//
// Exactly one source file of a test executable defines ANIMA_ALLOC_COUNTER_DEFINE before it
// includes this header: that file carries the replacement operators (a replacement operator new
// must be defined once per program and cannot be inline). Every other file may include it
// without the define and call allocation_count().
//
// new[] and the nothrow forms reach the replaced operator new through their default definitions,
// so they are counted as well. Read the count around the calls under test and check afterwards:
// doctest itself may allocate while it records a CHECK.
//
//   const long before = anima::test::allocation_count();
//   ... per-frame calls ...
//   const long after = anima::test::allocation_count();
//   CHECK(after == before);
//
// allocation_counter_works() proves the replacement is the one the program uses (a counter that
// never moves would make every allocation check pass), so each allocation test CHECKs it too.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace anima::test {

long allocation_count();

// True when one direct ::operator new call (which the compiler may not elide, unlike a
// new-expression) moves the counter by exactly one.
inline bool allocation_counter_works() {
  const long before = allocation_count();
  void* p = ::operator new(24);
  const long after = allocation_count();
  ::operator delete(p);
  return after == before + 1;
}

}  // namespace anima::test

#ifdef ANIMA_ALLOC_COUNTER_DEFINE
namespace anima::test {
namespace {
std::atomic<long> g_allocations{0};
}
long allocation_count() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace anima::test

void* operator new(std::size_t n) {
  anima::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif
