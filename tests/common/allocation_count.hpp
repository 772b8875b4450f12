#pragma once
// The allocation counter of a test binary whose global operator new is replaced by common/counting_new.hpp
// (included in exactly one of its .cpp files); any file of that binary may read it.
#include <atomic>
#include <cstddef>

namespace grconv::testing {
// Every allocation from any thread since the start of the process: operator new in every form, and OpenCV's
// cv::fastMalloc (cv::Mat buffers, the C API's work images), which is counted in both.
inline std::atomic<long> g_allocations{0};
inline std::atomic<long> g_opencv_allocations{0};
inline long allocation_count() { return g_allocations.load(); }
// This thread's allocations only (for code under test beside threads of a library that allocates, e.g. roscpp's).
inline thread_local long t_allocations = 0;
// The largest single request since the last reset_largest_allocation(): proves a parser never asks for the
// size a file merely claims.
inline std::atomic<std::size_t> g_largest_allocation{0};
inline std::size_t largest_allocation() { return g_largest_allocation.load(); }
inline void reset_largest_allocation() { g_largest_allocation.store(0); }
inline long opencv_allocation_count() { return g_opencv_allocations.load(); }
}  // namespace grconv::testing
