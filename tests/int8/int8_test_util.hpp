#pragma once
// Helpers for the int8 tests: owned activation buffers with halo and guard bytes laid out as the executor does,
// and a random GR-ConvNet3 (float weights) for model-level tests that need no ../shared data.
#include <cmath>
#include <cstdint>
#include <memory>
#include <new>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/int8/int8_ops.hpp"
#include "model/runtime/graph/architecture.hpp"

namespace grconv::testing {

struct OwnedActivation {
  std::vector<uint8_t> buffer;
  kernels::int8::ActivationView view;

  OwnedActivation(int h, int w, int c, int halo, int32_t zero_point, uint8_t guard_fill = 0xA5) {
    namespace k8 = kernels::int8;
    view.h = h, view.w = w, view.c = c, view.halo = halo, view.zero_point = zero_point;
    view.pixel_stride = k8::channel_stride(c);
    view.row_stride = int64_t(w + 2 * halo) * view.pixel_stride;
    const size_t body = size_t(view.row_stride) * size_t(h + 2 * halo);
    buffer.assign(body + 2 * k8::kActivationGuardBytes, guard_fill);
    std::memset(buffer.data() + k8::kActivationGuardBytes, int(zero_point), body);
    view.data = buffer.data() + k8::kActivationGuardBytes + int64_t(halo) * view.row_stride +
                int64_t(halo) * view.pixel_stride;
  }
  OwnedActivation(const OwnedActivation&) = delete;

  uint8_t& at(int y, int x, int c) { return view.pixel(y, x)[c]; }
  uint8_t at(int y, int x, int c) const { return view.pixel(y, x)[c]; }

  // Interior bytes HWC (channels [0, c)), for comparisons.
  std::vector<uint8_t> interior() const {
    std::vector<uint8_t> v;
    for (int y = 0; y < view.h; ++y)
      for (int x = 0; x < view.w; ++x)
        for (int c = 0; c < view.c; ++c) v.push_back(at(y, x, c));
    return v;
  }
  void fill_random(std::mt19937& rng) {
    std::uniform_int_distribution<int> d(0, 255);
    for (int y = 0; y < view.h; ++y)
      for (int x = 0; x < view.w; ++x)
        for (int c = 0; c < view.c; ++c) at(y, x, c) = uint8_t(d(rng));
  }
};

// A 64-byte aligned blob for packed weights.
struct AlignedBlob {
  struct Free {
    void operator()(uint8_t* p) const { ::operator delete(p, std::align_val_t(64)); }
  };
  std::unique_ptr<uint8_t, Free> data;
  explicit AlignedBlob(size_t n) : data(static_cast<uint8_t*>(::operator new(n < 64 ? 64 : n, std::align_val_t(64)))) {}
  uint8_t* get() const { return data.get(); }
};

// Random BN-equipped GR-ConvNet3 weights with PyTorch-like magnitudes (fan-in scaled), deterministic.
inline ModelWeights random_weights(const Architecture& arch, uint32_t seed) {
  ModelWeights w;
  w.arch = arch;
  std::mt19937 rng(seed);
  for (const auto& [name, shape] : expected_tensor_shapes(arch)) {
    Tensor t(shape);
    const bool is_weight = name.ends_with(".weight") && shape.size() == 4;
    const double fan_in = is_weight ? double(shape[1] * shape[2] * shape[3]) : 1.0;
    std::normal_distribution<float> n(0.0f, float(is_weight ? 1.2 / std::sqrt(fan_in) : 0.1));
    std::uniform_real_distribution<float> u(0.5f, 1.5f);
    for (float& v : t.data) {
      if (name.ends_with("running_var")) v = u(rng);
      else if (name.ends_with(".weight") && shape.size() == 1) v = u(rng);  // BN gamma
      else v = n(rng);
    }
    w.tensors[name] = std::move(t);
  }
  return w;
}

// A random network input [n, h, w]: depth-like smooth channel plus RGB-like channels.
inline Tensor random_input(int n, int h, int w, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  Tensor t({n, h, w});
  for (int c = 0; c < n; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        t.data[(size_t(c) * h + y) * w + x] =
            c == 0 ? 0.3f * std::sin(0.2f * float(x)) * std::cos(0.15f * float(y)) + 0.05f * u(rng) : u(rng);
  return t;
}

}  // namespace grconv::testing
