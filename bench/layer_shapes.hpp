#pragma once
// The GR-ConvNet3 layer shapes of the benchmarks and the `grconv bench` report, for any channel size C, n input
// channels and a square input. Nothing here lists layers: they come from the model's own tables,
// layer_table() (the network as specified) and quant::int8_graph() (what the int8 executor runs: conv6 ∘ heads
// composed by the quantizer), with the spatial sizes walked through from the input.
//
// MAC convention (the same as ../shared/peers/model.py, so GMAC/s compare with the peer table): a convolution
// counts every tap including those over zero padding (what a direct kernel computes); a transposed
// convolution counts the useful (input pixel, tap) pairs that land inside the output.
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "model/runtime/graph/architecture.hpp"
#include "model/runtime/quant/quantized_model.hpp"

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

// Output size and MACs of a layer whose geometry and input size are set.
inline void complete(LayerShape& l) {
  const int k = l.kernel, s = l.stride, p = l.padding, op = l.output_padding;
  if (l.transposed) {
    l.out_h = (l.in_h - 1) * s - 2 * p + k + op, l.out_w = (l.in_w - 1) * s - 2 * p + k + op;
    l.macs = int64_t{l.in_channels} * l.out_channels * transposed_taps_1d(l.in_h, l.out_h, k, s, p) *
             transposed_taps_1d(l.in_w, l.out_w, k, s, p);
  } else {
    l.out_h = (l.in_h + 2 * p - k) / s + 1, l.out_w = (l.in_w + 2 * p - k) / s + 1;
    l.macs = int64_t{l.out_channels} * l.out_h * l.out_w * l.in_channels * k * k;
  }
}

inline Architecture architecture(int c, int n) {
  Architecture arch;
  arch.channels = c, arch.input_channels = n;
  return arch;
}
}  // namespace detail

// The network as specified, in execution order (layer_table()); the four 1-channel 2×2 heads are one 4-output
// convolution "heads" (how a kernel computes them).
inline std::vector<LayerShape> grconv_layers(int c, int n = 4, int size = 224) {
  const Architecture arch = detail::architecture(c, n);
  std::set<std::string> residual_adds;  // the float table lists convolutions only: the wiring is int8_graph's
  for (const auto& q : quant::int8_graph(arch))
    if (!q.residual.empty()) residual_adds.insert(q.name);
  std::vector<LayerShape> layers;
  int h = size, w = size;  // the input of the next layer (the heads all read conv6's output)
  for (const LayerSpec& s : layer_table(arch)) {
    const bool head = std::find(std::begin(kHeadNames), std::end(kHeadNames), s.name) != std::end(kHeadNames);
    if (head && !layers.empty() && layers.back().name == "heads") {
      layers.back().out_channels += s.out_channels;
      detail::complete(layers.back());
      continue;
    }
    LayerShape l;
    l.name = head ? "heads" : s.name;
    l.transposed = s.op == LayerOp::conv_transpose;
    l.in_channels = s.in_channels, l.out_channels = s.out_channels, l.in_h = h, l.in_w = w;
    l.kernel = s.kernel, l.stride = s.stride, l.padding = s.padding, l.output_padding = s.output_padding;
    l.relu = s.relu;
    l.residual_add = residual_adds.count(s.name) > 0;
    detail::complete(l);
    if (!head) h = l.out_h, w = l.out_w;
    layers.push_back(std::move(l));
  }
  return layers;
}

// What the int8 executor runs, in execution order (quant::int8_graph()): "heads" is conv6 ∘ heads, one
// 10×10 convolution C → 4 over conv5's output.
inline std::vector<LayerShape> int8_layers(int c, int n = 4, int size = 224) {
  std::map<std::string, std::pair<int, int>> sizes = {{"input", {size, size}}};
  std::vector<LayerShape> layers;
  for (const auto& q : quant::int8_graph(detail::architecture(c, n))) {
    LayerShape l;
    l.name = q.name;
    l.transposed = q.kind == quant::QLayerKind::conv_transpose;
    l.in_channels = q.in_channels, l.out_channels = q.out_channels;
    l.in_h = sizes.at(q.input).first, l.in_w = sizes.at(q.input).second;
    l.kernel = q.kernel, l.stride = q.stride, l.padding = q.padding, l.output_padding = q.output_padding;
    l.relu = q.relu;
    l.residual_add = !q.residual.empty();
    detail::complete(l);
    if (!q.output.empty()) sizes[q.output] = {l.out_h, l.out_w};
    layers.push_back(std::move(l));
  }
  return layers;
}

inline int64_t network_macs(int c, int n = 4, int size = 224) {
  int64_t total = 0;
  for (const auto& l : grconv_layers(c, n, size)) total += l.macs;
  return total;
}

inline int64_t int8_executed_macs(int c, int n = 4, int size = 224) {
  int64_t total = 0;
  for (const auto& l : int8_layers(c, n, size)) total += l.macs;
  return total;
}

}  // namespace grconv::bench
