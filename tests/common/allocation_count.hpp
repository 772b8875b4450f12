#pragma once
// The allocation counter of a test binary whose global operator new is replaced by common/counting_new.hpp
// (included in exactly one of its .cpp files); any file of that binary may read it.
#include <atomic>

namespace grconv::testing {
// Every allocation from any thread since the start of the process.
inline std::atomic<long> g_allocations{0};
inline long allocation_count() { return g_allocations.load(); }
// This thread's allocations only (for code under test beside threads of a library that allocates, e.g. roscpp's).
inline thread_local long t_allocations = 0;
}  // namespace grconv::testing
