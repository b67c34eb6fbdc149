#pragma once
// A counting global allocator for the "allocates nothing" tests and benchmarks: link the
// springbok_counting_allocator target (an object library, so its replacements of the
// global operator new/delete and of malloc/calloc/realloc are always linked in) and
// count around the code under test:
//   springbok::testing::count_allocations(true);
//   run();
//   springbok::testing::count_allocations(false);
//   EXPECT_EQ(springbok::testing::allocations(), 0);
// Counting is per thread (only the calling thread's allocations are counted, so a
// helper thread such as a log writer may allocate), off at start.
namespace springbok::testing {

/// Counting on or off for the calling thread.
void count_allocations(bool on);
/// Allocations counted on the calling thread since the last reset: every form of global
/// operator new, and malloc/calloc/realloc called directly (Eigen's dynamic matrices)
/// where counts_malloc().
long allocations();
void reset_allocations();
/// False under AddressSanitizer, which owns malloc: then only operator new is counted.
bool counts_malloc();

}  // namespace springbok::testing
