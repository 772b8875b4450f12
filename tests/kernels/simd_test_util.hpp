#pragma once
// Helpers for the SIMD int8 kernel tests: the ISA kernel sets under test (the dispatch table's, each skipped at
// run time when the CPU lacks it), activation buffers laid out as the executor lays them out (zero-point halo, padded
// channels, guard bytes) that can also sit against an inaccessible page, and random layer parameters.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::testing {

namespace k8 = kernels::int8;

// The SIMD ISAs of the dispatch table (k8::built_kernel_sets(), scalar left out), whether or not this CPU
// runs them: the parameters of the per-ISA suites.
inline std::vector<std::string> built_simd_isa_names() {
  std::vector<std::string> names;
  for (const k8::Int8Kernels* set : k8::built_kernel_sets())
    if (set->isa != kernels::Isa::scalar) names.push_back(kernels::isa_name(set->isa));
  if (names.empty()) names.push_back("none");  // keeps the parameterised suites instantiated
  return names;
}

// The table's set for `name` (a k8::Int8Kernels), or GTEST_SKIP when the CPU cannot run it (or nothing was
// built).
#define GRCONV_REQUIRE_SIMD_SET(name, out_set)                                                                        \
  do {                                                                                                                \
    const ::grconv::kernels::int8::Int8Kernels* found_ = nullptr;                                                     \
    for (const auto* s_ : ::grconv::kernels::int8::built_kernel_sets())                                               \
      if (name == ::grconv::kernels::isa_name(s_->isa)) found_ = s_;                                                  \
    if (!found_) GTEST_SKIP() << "no SIMD int8 kernels built";                                                        \
    out_set = *found_;                                                                                                \
    if (!::grconv::kernels::isa_supported_by_cpu(out_set.isa))                                                        \
      GTEST_SKIP() << name << " is not supported by this CPU (" << ::grconv::kernels::describe_cpu_features() << ")"; \
  } while (0)

// Bytes that are either a std::vector or a region whose end (fence_end) or start touches a PROT_NONE page, so
// an over-read past the declared guard bytes faults.
class FencedBytes {
 public:
  enum class Fence { none, after, before };
  FencedBytes(size_t n, Fence fence) : n_(n), fence_(fence) {
    if (fence == Fence::none) {
      vec_.assign(n, 0);
      data_ = vec_.data();
      return;
    }
    page_ = size_t(sysconf(_SC_PAGESIZE));
    const size_t body = (n + page_ - 1) / page_ * page_;
    map_bytes_ = body + 2 * page_;
    void* m = mmap(nullptr, map_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) throw std::bad_alloc();
    map_ = static_cast<uint8_t*>(m);
    mprotect(map_, page_, PROT_NONE);
    mprotect(map_ + page_ + body, page_, PROT_NONE);
    data_ = fence == Fence::after ? map_ + page_ + body - n : map_ + page_;
  }
  ~FencedBytes() {
    if (map_) munmap(map_, map_bytes_);
  }
  FencedBytes(const FencedBytes&) = delete;
  FencedBytes& operator=(const FencedBytes&) = delete;
  uint8_t* data() const { return data_; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  Fence fence_;
  std::vector<uint8_t> vec_;
  uint8_t* data_ = nullptr;
  uint8_t* map_ = nullptr;
  size_t map_bytes_ = 0, page_ = 0;
};

// An activation as the executor lays it out: guard | halo rows | (halo | interior | halo) rows | guard.
class Activation {
 public:
  static constexpr uint8_t kGuardFill = 0xA5;
  Activation(int h, int w, int c, int halo, int32_t zero_point, FencedBytes::Fence fence = FencedBytes::Fence::none)
      : bytes_(size_for(h, w, c, halo), fence) {
    view.h = h, view.w = w, view.c = c, view.halo = halo, view.zero_point = zero_point;
    view.pixel_stride = k8::channel_stride(c);
    view.row_stride = int64_t(w + 2 * halo) * view.pixel_stride;
    std::memset(bytes_.data(), kGuardFill, bytes_.size());
    std::memset(bytes_.data() + k8::kActivationGuardBytes, int(zero_point), body_bytes());
    view.data = bytes_.data() + k8::kActivationGuardBytes + int64_t(halo) * view.row_stride +
                int64_t(halo) * view.pixel_stride;
  }
  k8::ActivationView view;

  uint8_t& at(int y, int x, int c) { return view.pixel(y, x)[c]; }
  uint8_t at(int y, int x, int c) const { return view.pixel(y, x)[c]; }
  void fill_random(std::mt19937& rng, int lo = 0, int hi = 255) {
    std::uniform_int_distribution<int> d(lo, hi);
    for (int y = 0; y < view.h; ++y)
      for (int x = 0; x < view.w; ++x)
        for (int c = 0; c < view.c; ++c) at(y, x, c) = uint8_t(d(rng));
  }
  // Every byte of the buffer (guards, halo, padded channels, interior).
  std::vector<uint8_t> all_bytes() const { return {bytes_.data(), bytes_.data() + bytes_.size()}; }
  // Index of a buffer byte → (y, x, c) inside the interior with c < view.c, or false.
  bool interior_position(size_t index, int& y, int& x, int& c) const {
    const int64_t off = int64_t(index) - k8::kActivationGuardBytes;
    if (off < 0 || off >= int64_t(body_bytes())) return false;
    const int64_t row = off / view.row_stride, col = off % view.row_stride;
    y = int(row) - view.halo;
    x = int(col / view.pixel_stride) - view.halo;
    c = int(col % view.pixel_stride);
    return y >= 0 && y < view.h && x >= 0 && x < view.w && c < view.c;
  }

 private:
  static size_t size_for(int h, int w, int c, int halo) {
    return size_t(k8::channel_stride(c)) * size_t(w + 2 * halo) * size_t(h + 2 * halo) + 2 * k8::kActivationGuardBytes;
  }
  size_t body_bytes() const { return size_t(view.row_stride) * size_t(view.h + 2 * view.halo); }
  FencedBytes bytes_;
};

// 64-byte aligned bytes (packed weights, scratch).
struct Aligned {
  struct Free {
    void operator()(uint8_t* p) const { ::operator delete(p, std::align_val_t(64)); }
  };
  std::unique_ptr<uint8_t, Free> ptr;
  explicit Aligned(size_t n) : ptr(static_cast<uint8_t*>(::operator new(n < 64 ? 64 : n, std::align_val_t(64)))) {
    std::memset(ptr.get(), 0x5A, n < 64 ? 64 : n);  // garbage: a kernel must not depend on its contents
  }
  uint8_t* get() const { return ptr.get(); }
};

// Random quantized layer parameters with realistic magnitudes (outputs spread over [0, 255]).
struct RandomLayer {
  std::vector<int8_t> weights;
  std::vector<int32_t> bias, multiplier, shift;
  std::vector<float> output_scale;
  k8::ConvParams params;

  // sensitive: weights in [−2, 2], shift 0 (output ≈ 0.5–1 × accumulator), so one wrong tap changes outputs.
  RandomLayer(const k8::ConvGeometry& g, int32_t input_zero_point, std::mt19937& rng, bool allow_left_shift,
              bool sensitive = false) {
    std::uniform_int_distribution<int> w(-127, 127), b(-20000, 20000);
    std::uniform_int_distribution<int32_t> m(int32_t(1) << 30, INT32_MAX);
    // acc spans roughly ±(127·255·taps·in_c); aim at outputs of tens to hundreds of steps.
    const double span = 127.0 * 128.0 * g.kernel * g.kernel * g.in_c;
    const int base = -int(std::log2(span / 128.0)) - 1;
    std::uniform_int_distribution<int> sh(base - 2, base + 1);
    weights.resize(size_t(g.out_c) * g.kernel * g.kernel * g.in_c);
    for (auto& v : weights) v = int8_t(w(rng));
    for (int o = 0; o < g.out_c; ++o) {
      bias.push_back(b(rng));
      multiplier.push_back(m(rng));
      int s = sh(rng);
      if (allow_left_shift && o % 7 == 3) s = 1 + o % 3;  // exercise the saturating left shift
      shift.push_back(std::max(s, k8::kMinShift));
      output_scale.push_back(std::uniform_real_distribution<float>(1e-5f, 1e-2f)(rng));
    }
    if (sensitive) {
      std::uniform_int_distribution<int> small(-2, 2), small_bias(-20, 20);
      for (auto& v : weights) v = int8_t(small(rng));
      for (auto& v : bias) v = small_bias(rng);
      for (auto& v : shift) v = 0;
    }
    if (g.out_c > 2) multiplier[1] = 0;  // a zero multiplier (a dead channel) must work too
    params.weights = weights.data();
    params.bias = bias.data();
    params.multiplier = multiplier.data();
    params.shift = shift.data();
    params.output_scale = output_scale.data();
    params.input_zero_point = input_zero_point;
  }
};

}  // namespace grconv::testing
