#pragma once
// Counts global operator new calls in this test binary (alloc_counter.cpp replaces it): proves hot paths
// allocate nothing per frame.
#include <cstddef>

namespace grconv::testing {
size_t allocation_count();
}
