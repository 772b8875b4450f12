#pragma once
// The XNNPACK peer of bench_kernels: one GR-ConvNet layer shape run through XNNPACK's QS8 operators (Debian's
// libxnnpack-dev, the 2022-02 snapshot, operator API: create once, setup once, xnn_run_operator per frame) on its
// own pthreadpool with the same thread count. What each layer maps to, as an XNNPACK user would write it:
//   - convolutions (conv1..3, the residual convs, the 2×2 heads as one 4-output conv):
//     xnn_create_convolution2d_nhwc_qs8;
//   - conv4/conv5 (transposed, stride 2): xnn_create_deconvolution2d_nhwc_qs8 (padding p, adjustment =
//     output_padding);
//   - conv6 (transposed, stride 1): a plain convolution with padding k − 1 − p, as we run it;
//   - a residual block's second conv: the conv then xnn_create_add_nd_qs8 (XNNPACK has no fused residual
//     add; our kernel fuses it), both timed.
// Data are random int8 (timing does not depend on values); scales are chosen inside XNNPACK's accepted range.
// Built only when CMake finds XNNPACK and pthreadpool (GRCONV_HAVE_XNNPACK).
#include <pthreadpool.h>
#include <xnnpack.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/layer_shapes.hpp"

namespace grconv::bench {

class XnnpackLayer {
 public:
  XnnpackLayer(const LayerShape& s, int threads) : shape_(s) {
    try {
      create(s, threads);
    } catch (...) {
      release();  // a failed create must not leak the pool or an operator
      throw;
    }
  }
  XnnpackLayer(const XnnpackLayer&) = delete;
  XnnpackLayer& operator=(const XnnpackLayer&) = delete;
  ~XnnpackLayer() { release(); }

  void run() {
    check(xnn_run_operator(conv_, pool_), "xnn_run_operator");
    if (add_) check(xnn_run_operator(add_, pool_), "xnn_run_operator (add)");
  }

  // What XNNPACK was asked to do, for the benchmark label.
  std::string description() const {
    std::string d = shape_.transposed && shape_.stride > 1 ? "deconvolution2d_nhwc_qs8" : "convolution2d_nhwc_qs8";
    if (shape_.residual_add) d += " + add_nd_qs8";
    return d;
  }

 private:
  void create(const LayerShape& s, int threads) {
    static const xnn_status init = xnn_initialize(nullptr);
    check(init, "xnn_initialize");
    if (threads > 1) {
      pool_ = pthreadpool_create(size_t(threads));
      if (!pool_) throw std::runtime_error("pthreadpool_create failed");
    }
    const bool deconv = s.transposed && s.stride > 1;
    const int pad = s.transposed && s.stride == 1 ? s.kernel - 1 - s.padding : s.padding;
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> byte(-127, 127);
    auto fill = [&](std::vector<int8_t>& v, size_t n) {
      v.resize(n);
      for (auto& x : v) x = int8_t(byte(rng));
    };
    fill(input_, size_t(s.in_h) * s.in_w * s.in_channels);
    fill(weights_, size_t(s.out_channels) * s.kernel * s.kernel * s.in_channels);  // [out][kh][kw][in]
    for (int o = 0; o < s.out_channels; ++o) bias_.push_back(int32_t(rng() % 20000) - 10000);
    output_.resize(size_t(s.out_h) * s.out_w * s.out_channels);
    const float in_scale = 0.05f, w_scale = 0.02f, out_scale = 0.5f;  // requantization scale 2e-3
    const int8_t out_zp = 0, out_min = s.relu ? out_zp : int8_t(-128), out_max = 127;
    const auto cin = size_t(s.in_channels), cout = size_t(s.out_channels);
    const auto p = uint32_t(pad), k = uint32_t(s.kernel), st = uint32_t(s.stride);
    if (deconv) {
      check(xnn_create_deconvolution2d_nhwc_qs8(p, p, p, p, k, k, st, st, 1, 1, 1, cin, cout, cin, cout, 3, in_scale,
                                                w_scale, weights_.data(), bias_.data(), out_zp, out_scale, out_min,
                                                out_max, 0, &conv_),
            "xnn_create_deconvolution2d_nhwc_qs8");
      check(xnn_setup_deconvolution2d_nhwc_qs8(conv_, 1, size_t(s.in_h), size_t(s.in_w), uint32_t(s.output_padding),
                                               uint32_t(s.output_padding), input_.data(), output_.data(), pool_),
            "xnn_setup_deconvolution2d_nhwc_qs8");
    } else {
      check(xnn_create_convolution2d_nhwc_qs8(p, p, p, p, k, k, st, st, 1, 1, 1, cin, cout, cin, cout, 3, in_scale,
                                              w_scale, weights_.data(), bias_.data(), out_zp, out_scale, out_min,
                                              out_max, 0, &conv_),
            "xnn_create_convolution2d_nhwc_qs8");
      check(xnn_setup_convolution2d_nhwc_qs8(conv_, 1, size_t(s.in_h), size_t(s.in_w), input_.data(), output_.data(),
                                             pool_),
            "xnn_setup_convolution2d_nhwc_qs8");
    }
    if (s.residual_add) {
      fill(residual_, output_.size());
      added_.resize(output_.size());
      check(xnn_create_add_nd_qs8(out_zp, out_scale, 7, 0.4f, 0, 0.6f, -128, 127, 0, &add_), "xnn_create_add_nd_qs8");
      const size_t dims[4] = {1, size_t(s.out_h), size_t(s.out_w), cout};
      check(xnn_setup_add_nd_qs8(add_, 4, dims, 4, dims, output_.data(), residual_.data(), added_.data(), pool_),
            "xnn_setup_add_nd_qs8");
    }
  }
  void release() {
    if (add_) xnn_delete_operator(add_);
    if (conv_) xnn_delete_operator(conv_);
    if (pool_) pthreadpool_destroy(pool_);
    add_ = conv_ = nullptr, pool_ = nullptr;
  }

  static void check(xnn_status status, const char* what) {
    if (status != xnn_status_success)
      throw std::runtime_error(std::string(what) + " failed (xnn_status " + std::to_string(int(status)) + ")");
  }

  LayerShape shape_;
  pthreadpool_t pool_ = nullptr;
  xnn_operator_t conv_ = nullptr, add_ = nullptr;
  std::vector<int8_t> input_, weights_, output_, residual_, added_;
  std::vector<int32_t> bias_;
};

}  // namespace grconv::bench
