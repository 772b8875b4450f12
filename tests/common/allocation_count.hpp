#pragma once
// The allocation counter of a test binary whose global operator new is replaced by common/counting_new.hpp
// (included in exactly one of its .cpp files); any file of that binary may read it.
#include <atomic>

namespace grconv::testing {
// Every allocation from any thread since the start of the process: operator new in every form, and OpenCV's
// cv::fastMalloc (cv::Mat buffers, the C API's work images), which is counted in both.
inline std::atomic<long> g_allocations{0};
inline std::atomic<long> g_opencv_allocations{0};
inline long allocation_count() { return g_allocations.load(); }
inline long opencv_allocation_count() { return g_opencv_allocations.load(); }
}  // namespace grconv::testing
