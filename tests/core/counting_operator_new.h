#ifndef RBPLAN_TESTS_CORE_COUNTING_OPERATOR_NEW_H_
#define RBPLAN_TESTS_CORE_COUNTING_OPERATOR_NEW_H_

// Replaces the global operator new with one that counts, so that a test's
// count of heap allocations is exact rather than inferred from heap
// statistics. Include it in exactly one file of a test binary (the
// replacement is the program's). The counter is the one piece of global
// state the replacement needs: operator new has no other place to count.

#include <atomic>
#include <cstdlib>
#include <new>

namespace rbplan::testing {
inline std::atomic<long>& AllocationCount() {
  static std::atomic<long> count{0};
  return count;
}
inline long Allocations() { return AllocationCount().load(); }
}  // namespace rbplan::testing

// GCC pairs its knowledge of ::operator new with the free below through the
// standard library's inlined allocators and may warn of a mismatch; they
// match here (malloc in new, free in delete).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  rbplan::testing::AllocationCount().fetch_add(1, std::memory_order_relaxed);
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
#pragma GCC diagnostic pop

#endif  // RBPLAN_TESTS_CORE_COUNTING_OPERATOR_NEW_H_
