// The counting allocator counts what it claims: every form of operator new and (outside
// AddressSanitizer) malloc/calloc/realloc, on the calling thread only, only while on.
#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include <gtest/gtest.h>

#include "counting_allocator.hpp"

namespace springbok::testing {
namespace {

// Called through volatile pointers so the compiler cannot elide the pair.
void* (*volatile g_new)(std::size_t) = &::operator new;
void* (*volatile g_malloc)(std::size_t) = &std::malloc;

TEST(CountingAllocator, CountsEveryOperatorNewWhileOn) {
  reset_allocations();
  ::operator delete(g_new(8));
  EXPECT_EQ(allocations(), 0) << "counting is off at start";
  count_allocations(true);
  ::operator delete(g_new(8));
  ::operator delete[](::operator new[](8));
  ::operator delete(::operator new(64, std::align_val_t{64}), std::align_val_t{64});
  count_allocations(false);
  EXPECT_EQ(allocations(), 3);
  reset_allocations();
  EXPECT_EQ(allocations(), 0);
}

TEST(CountingAllocator, CountsMallocOnceAndNewOnce) {
  if (!counts_malloc()) GTEST_SKIP() << "AddressSanitizer owns malloc";
  reset_allocations();
  count_allocations(true);
  void* p = g_malloc(8);
  p = std::realloc(p, 64);
  std::free(p);
  std::free(std::calloc(2, 8));
  ::operator delete(g_new(8));  // allocates through glibc directly: one count, not two
  count_allocations(false);
  EXPECT_EQ(allocations(), 4);
}

TEST(CountingAllocator, OtherThreadsAreNotCounted) {
  std::atomic<int> stage{0};
  std::thread t([&] {
    while (stage.load() != 1) std::this_thread::yield();
    count_allocations(true);  // its own switch: counts on that thread only
    ::operator delete(g_new(8));
    count_allocations(false);
    stage = 2;
  });
  reset_allocations();
  count_allocations(true);
  stage = 1;  // the other thread allocates while this one counts
  while (stage.load() != 2) std::this_thread::yield();
  count_allocations(false);
  t.join();
  EXPECT_EQ(allocations(), 0);
}

}  // namespace
}  // namespace springbok::testing
