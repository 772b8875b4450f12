#pragma once
// The real GR-ConvNet3 layer shapes (DESIGN.md §2) for any channel size C, n input channels and a square
// input, in one place: the benchmarks, the `grconv bench` report and the docs use this table.
//
// MAC convention (the same as ../shared/peers/model.py, so GMAC/s compare with the peer table): a convolution
// counts every tap including those over zero padding (what a direct kernel computes); a transposed
// convolution counts the useful (input pixel, tap) pairs that land inside the output.
#include <cstdint>
#include <string>
#include <vector>

namespace grconv::bench {

struct LayerShape {
  std::string name;         // "conv1", "res1.conv1", ..., "heads" (the four 2×2 heads as one 4-output conv)
  bool transposed = false;  // ConvTranspose2d (weights [in, out, k, k])
  int in_channels = 0, out_channels = 0;
  int in_h = 0, in_w = 0, out_h = 0, out_w = 0;
  int kernel = 0, stride = 1, padding = 0, output_padding = 0;
  bool relu = false;
  bool residual_add = false;  // the second conv of a residual block adds the block input
  int64_t macs = 0;
};

namespace detail {
// Useful (input index, tap) pairs of a 1-D transposed convolution that land in [0, n_out).
inline int64_t transposed_taps_1d(int n_in, int n_out, int k, int s, int p) {
  int64_t count = 0;
  for (int i = 0; i < n_in; ++i)
    for (int t = 0; t < k; ++t) {
      const int o = i * s - p + t;
      if (o >= 0 && o < n_out) ++count;
    }
  return count;
}
}  // namespace detail

inline LayerShape conv_layer(std::string name, int cin, int cout, int h, int w, int k, int s, int p, bool relu) {
  LayerShape l{std::move(name), false, cin, cout, h, w, (h + 2 * p - k) / s + 1, (w + 2 * p - k) / s + 1, k, s, p, 0,
               relu, false, 0};
  l.macs = int64_t{cout} * l.out_h * l.out_w * cin * k * k;
  return l;
}

inline LayerShape transposed_layer(std::string name, int cin, int cout, int h, int w, int k, int s, int p, int op,
                                   bool relu) {
  LayerShape l{std::move(name), true, cin, cout, h, w, (h - 1) * s - 2 * p + k + op, (w - 1) * s - 2 * p + k + op,
               k, s, p, op, relu, false, 0};
  l.macs = int64_t{cin} * cout * detail::transposed_taps_1d(h, l.out_h, k, s, p) *
           detail::transposed_taps_1d(w, l.out_w, k, s, p);
  return l;
}

// Execution order; the four 1-channel 2×2 heads are one 4-output convolution (what the int8 executor runs).
inline std::vector<LayerShape> grconv_layers(int c, int n = 4, int size = 224) {
  std::vector<LayerShape> layers;
  layers.push_back(conv_layer("conv1", n, c, size, size, 9, 1, 4, true));
  layers.push_back(conv_layer("conv2", c, 2 * c, size, size, 4, 2, 1, true));
  const int h2 = layers.back().out_h;
  layers.push_back(conv_layer("conv3", 2 * c, 4 * c, h2, h2, 4, 2, 1, true));
  const int h3 = layers.back().out_h;
  for (int r = 1; r <= 5; ++r) {
    const std::string p = "res" + std::to_string(r) + ".";
    layers.push_back(conv_layer(p + "conv1", 4 * c, 4 * c, h3, h3, 3, 1, 1, true));
    layers.push_back(conv_layer(p + "conv2", 4 * c, 4 * c, h3, h3, 3, 1, 1, false));
    layers.back().residual_add = true;
  }
  layers.push_back(transposed_layer("conv4", 4 * c, 2 * c, h3, h3, 4, 2, 1, 1, true));
  const int h4 = layers.back().out_h;
  layers.push_back(transposed_layer("conv5", 2 * c, c, h4, h4, 4, 2, 2, 1, true));
  const int h5 = layers.back().out_h;
  layers.push_back(transposed_layer("conv6", c, c, h5, h5, 9, 1, 4, 0, false));
  layers.push_back(conv_layer("heads", c, 4, h5, h5, 2, 1, 0, false));
  return layers;
}

inline int64_t network_macs(int c, int n = 4, int size = 224) {
  int64_t total = 0;
  for (const auto& l : grconv_layers(c, n, size)) total += l.macs;
  return total;
}

// What the int8 executor runs: conv6 and the four heads are linear, so the quantizer composes them into one
// 10×10 convolution C → 4 (model/runtime/quant/quantized_model.cpp); every other layer as specified.
inline int64_t int8_executed_macs(int c, int n = 4, int size = 224) {
  int64_t total = 0;
  for (const auto& l : grconv_layers(c, n, size)) {
    if (l.name == "conv6") continue;
    total += l.name == "heads" ? int64_t(l.out_h) * l.out_w * l.out_channels * l.in_channels * 10 * 10 : l.macs;
  }
  return total;
}

}  // namespace grconv::bench
