#pragma once
// Counts heap allocations made through operator new (and malloc-family calls routed through
// it by the C++ runtime) in this test executable, to prove the fixed-memory contract:
//   AllocationCounter c; run_the_hot_path(); EXPECT_EQ(c.count(), 0u);
#include <cstdint>

namespace tnr::test {

std::uint64_t allocations_so_far() noexcept;
std::uint64_t thread_allocations_so_far() noexcept;  // made by the calling thread only

class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(allocations_so_far()) {}
  std::uint64_t count() const noexcept { return allocations_so_far() - start_; }

 private:
  std::uint64_t start_;
};

// The calling thread's allocations only: proves a hot path allocation-free while a helper
// thread (e.g. the node prefetcher) allocates beside it.
class ThreadAllocationCounter {
 public:
  ThreadAllocationCounter() noexcept : start_(thread_allocations_so_far()) {}
  std::uint64_t count() const noexcept { return thread_allocations_so_far() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace tnr::test
