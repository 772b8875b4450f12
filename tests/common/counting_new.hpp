#pragma once
// Replaces the global operator new/delete of a test binary with counting versions, to prove that hot paths
// allocate nothing per frame. Include it in exactly ONE .cpp of the binary (it defines the replacements).
// Every form is replaced (plain, array, nothrow, aligned), all backed by malloc/free, so memory from any
// form may be freed by any delete (the standard library's nothrow forms, e.g. std::stable_sort's temporary
// buffer, must not reach the sanitizer's own allocator while delete goes to free()).
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "common/allocation_count.hpp"

namespace grconv::testing::counting_new_detail {
inline void* allocate(std::size_t n, std::size_t align) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  for (std::size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
       n > seen && !g_largest_allocation.compare_exchange_weak(seen, n, std::memory_order_relaxed);) {
  }
  if (align <= alignof(std::max_align_t)) return std::malloc(n ? n : 1);
  align = std::max(align, sizeof(void*));
  return std::aligned_alloc(align, (std::max<std::size_t>(n, 1) + align - 1) / align * align);
}
inline void* allocate_or_throw(std::size_t n, std::size_t align) {
  if (void* p = allocate(n, align)) return p;
  throw std::bad_alloc();
}
}  // namespace grconv::testing::counting_new_detail

namespace grconv_counting_new = grconv::testing::counting_new_detail;
void* operator new(std::size_t n) { return grconv_counting_new::allocate_or_throw(n, 0); }
void* operator new[](std::size_t n) { return grconv_counting_new::allocate_or_throw(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
  return grconv_counting_new::allocate_or_throw(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return grconv_counting_new::allocate_or_throw(n, std::size_t(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return grconv_counting_new::allocate(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return grconv_counting_new::allocate(n, 0); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return grconv_counting_new::allocate(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return grconv_counting_new::allocate(n, std::size_t(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

// OpenCV keeps its buffers off operator new: cv::Mat data (StdMatAllocator), the C API's cvCreateMat/cvAlloc
// (cv::inpaint's work images) and most internal scratch come from cv::fastMalloc. libopencv_core calls it, and
// cv::fastFree, through its PLT, so these definitions in the executable replace both for the whole process
// (the dynamic linker binds the library's calls to the executable's exported symbols; a binary that does not
// link OpenCV just carries two unused functions). 64-byte aligned as OpenCV's own; fastFree(nullptr) is a
// no-op. Each binary that relies on it has a test that a cv::Mat and a cvCreateMat are counted.
namespace cv {
void* fastMalloc(std::size_t size) {
  grconv::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  grconv::testing::g_opencv_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = nullptr;
  if (posix_memalign(&p, 64, size ? size : 1) != 0) throw std::bad_alloc();
  return p;
}
void fastFree(void* p) { std::free(p); }
}  // namespace cv
