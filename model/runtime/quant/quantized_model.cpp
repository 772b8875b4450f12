#include "model/runtime/quant/quantized_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "kernels/int8/int8_ops.hpp"
#include "model/base/error.hpp"

namespace grconv::quant {
namespace k8 = kernels::int8;

const char* to_string(QLayerKind kind) {
  switch (kind) {
    case QLayerKind::conv: return "conv";
    case QLayerKind::conv_transpose: return "conv_transpose";
    case QLayerKind::heads: return "heads";
  }
  return "?";
}

std::vector<QuantizedLayer> int8_graph(const Architecture& arch) {
  validate_architecture(arch);
  const int c = arch.channels;
  std::vector<QuantizedLayer> g;
  auto add = [&](std::string name, QLayerKind kind, int in, int out, int k, int s, int p, int op, bool relu,
                 std::string input, std::string output, std::string residual = "") {
    QuantizedLayer l;
    l.name = std::move(name);
    l.kind = kind;
    l.in_channels = in, l.out_channels = out, l.kernel = k, l.stride = s, l.padding = p, l.output_padding = op;
    l.relu = relu;
    l.input = std::move(input), l.output = std::move(output), l.residual = std::move(residual);
    g.push_back(std::move(l));
  };
  add("conv1", QLayerKind::conv, arch.input_channels, c, 9, 1, 4, 0, true, "input", "conv1");
  add("conv2", QLayerKind::conv, c, 2 * c, 4, 2, 1, 0, true, "conv1", "conv2");
  add("conv3", QLayerKind::conv, 2 * c, 4 * c, 4, 2, 1, 0, true, "conv2", "conv3");
  std::string x = "conv3";
  for (int r = 1; r <= kResidualBlocks; ++r) {
    const std::string p = "res" + std::to_string(r);
    add(p + ".conv1", QLayerKind::conv, 4 * c, 4 * c, 3, 1, 1, 0, true, x, p + ".mid");
    add(p + ".conv2", QLayerKind::conv, 4 * c, 4 * c, 3, 1, 1, 0, false, p + ".mid", p, x);
    x = p;
  }
  add("conv4", QLayerKind::conv_transpose, 4 * c, 2 * c, 4, 2, 1, 1, true, x, "conv4");
  add("conv5", QLayerKind::conv_transpose, 2 * c, c, 4, 2, 2, 1, true, "conv4", "conv5");
  // conv6 (ConvTranspose2d k 9, s 1, p 4 == Conv2d k 9, p 4 with the kernel flipped) has no BN and no ReLU,
  // and the heads are linear: heads ∘ conv6 is ONE convolution, k 9 + 2 − 1 = 10, padding 4, C → 4.
  add("heads", QLayerKind::heads, c, arch.heads, 10, 1, 4, 0, false, "conv5", "");
  return g;
}

std::vector<std::string> int8_tensor_names(const Architecture& arch) {
  std::vector<std::string> names = {"input"};
  for (const auto& l : int8_graph(arch))
    if (!l.output.empty()) names.push_back(l.output);
  return names;
}

bool int8_tensor_is_relu(const Architecture& arch, const std::string& tensor) {
  for (const auto& l : int8_graph(arch))
    if (l.output == tensor) return l.relu;
  return false;
}

int int8_tensor_channels(const Architecture& arch, const std::string& tensor) {
  if (tensor == "input") return arch.input_channels;
  for (const auto& l : int8_graph(arch))
    if (l.output == tensor) return l.out_channels;
  throw Error("int8 graph: no tensor '" + tensor + "'");
}

std::vector<std::string> residual_stream_tensors(const Architecture& arch) {
  std::vector<std::string> stream;
  for (const auto& l : int8_graph(arch)) {
    if (l.residual.empty()) continue;
    if (stream.empty()) stream.push_back(l.residual);
    stream.push_back(l.output);
  }
  return stream;
}

std::vector<int64_t> accumulator_bounds(const QuantizedLayer& layer) {
  const int64_t per_out = int64_t(layer.kernel) * layer.kernel * layer.in_channels;
  std::vector<int64_t> bounds(size_t(layer.out_channels), 0);
  for (int o = 0; o < layer.out_channels; ++o) {
    int64_t sum = 0;
    for (int64_t j = 0; j < per_out; ++j) sum += std::abs(int(layer.weights[size_t(o * per_out + j)]));
    bounds[size_t(o)] = std::abs(int64_t(layer.bias[size_t(o)])) + 255 * sum;
  }
  return bounds;
}

namespace {

void fail(const std::string& where, const std::string& what) { throw Error("int8 model: " + where + ": " + what); }

bool close_relative(double a, double b, double tol) {
  return std::fabs(a - b) <= tol * std::max(std::fabs(a), std::fabs(b)) + 1e-30;
}

void check_multiplier(const std::string& where, int32_t m, int32_t shift, double expected) {
  if (m != 0 && (m < (int32_t(1) << 30)))
    fail(where, "multiplier " + std::to_string(m) + " is not normalised to [2^30, 2^31)");
  if (shift < k8::kMinShift || shift > k8::kMaxShift) fail(where, "shift " + std::to_string(shift) + " out of range");
  const double stored = k8::dequantize_multiplier({m, shift});
  // 31-bit mantissa: relative error ≤ 2^-31; values below 2^-62 legitimately encode as zero.
  if (m == 0 ? expected > 1e-15 : !close_relative(stored, expected, 1e-6))
    fail(where, "multiplier " + std::to_string(stored) + " does not match the scales (expected " +
                    std::to_string(expected) + ")");
}

const TensorQuant& tensor_or_fail(const QuantizedModel& m, const std::string& name, const std::string& where) {
  auto it = m.tensors.find(name);
  if (it == m.tensors.end()) fail(where, "no quantization for tensor '" + name + "'");
  return it->second;
}

}  // namespace

void validate_quantized_model(const QuantizedModel& model) {
  validate_architecture(model.arch);
  const auto graph = int8_graph(model.arch);
  const auto names = int8_tensor_names(model.arch);
  for (const auto& name : names) {
    const std::string where = "tensor " + name;
    const auto& q = tensor_or_fail(model, name, where);
    if (q.scale.size() != size_t(int8_tensor_channels(model.arch, name)))
      fail(where, std::to_string(q.scale.size()) + " scales for " +
                      std::to_string(int8_tensor_channels(model.arch, name)) + " channels");
    for (double s : q.scale)
      if (!std::isfinite(s) || s <= 0) fail(where, "scale " + std::to_string(s) + " is not a positive number");
    if (q.zero_point < 0 || q.zero_point > 255) fail(where, "zero point out of [0, 255]");
    if (int8_tensor_is_relu(model.arch, name) && q.zero_point != 0)
      fail(where, "follows a ReLU but has zero point " + std::to_string(q.zero_point));
  }
  if (model.tensors.size() != names.size())
    fail("tensors", "unexpected activation entries (" + std::to_string(model.tensors.size()) + ", the graph has " +
                        std::to_string(names.size()) + ")");

  if (model.layers.size() != graph.size())
    fail("layers", std::to_string(model.layers.size()) + " layers, the graph has " + std::to_string(graph.size()));
  for (size_t li = 0; li < graph.size(); ++li) {
    const auto& l = model.layers[li];
    const auto& g = graph[li];
    const std::string where = "layer " + g.name;
    if (l.name != g.name || l.kind != g.kind || l.in_channels != g.in_channels || l.out_channels != g.out_channels ||
        l.kernel != g.kernel || l.stride != g.stride || l.padding != g.padding ||
        l.output_padding != g.output_padding || l.relu != g.relu || l.input != g.input || l.output != g.output ||
        l.residual != g.residual)
      fail(where, "geometry or wiring differs from the GR-ConvNet3 graph");
    const size_t out = size_t(l.out_channels);
    if (l.weights.size() != out * size_t(l.kernel * l.kernel * l.in_channels))
      fail(where, "weights have " + std::to_string(l.weights.size()) + " values");
    for (int8_t w : l.weights)
      if (w == -128) fail(where, "weight −128 (the format keeps weights in [−127, 127])");
    if (l.bias.size() != out) fail(where, "bias size");
    if (l.weight_scale.size() != out) fail(where, "weight scale size");
    for (float s : l.weight_scale)
      if (!std::isfinite(s) || s <= 0) fail(where, "weight scale " + std::to_string(s) + " is not a positive number");

    const auto bounds = accumulator_bounds(l);
    const double acc_limit = double(int64_t(1) << 31) - 1;
    for (size_t o = 0; o < out; ++o)
      if (double(bounds[o]) > acc_limit)
        fail(where, "channel " + std::to_string(o) + " can overflow the int32 accumulator");

    if (l.kind == QLayerKind::heads) {
      if (l.output_scale.size() != out) fail(where, "output scale size");
      if (l.out_channels > k8::kMaxHeads) fail(where, "too many heads");
      for (size_t o = 0; o < out; ++o)
        if (!std::isfinite(l.output_scale[o]) || !close_relative(l.output_scale[o], l.weight_scale[o], 1e-6))
          fail(where, "output scale does not match the weight scale");
      continue;
    }
    if (l.multiplier.size() != out || l.shift.size() != out) fail(where, "multiplier/shift size");
    const auto& s_out = tensor_or_fail(model, l.output, where).scale;
    const double fine = l.residual.empty() ? 1.0 : double(1 << k8::kResidualFineBits);
    for (size_t o = 0; o < out; ++o) {
      const double expected = l.weight_scale[o] / s_out[o] * fine;
      check_multiplier(where + " channel " + std::to_string(o), l.multiplier[o], l.shift[o], expected);
      // With a fused residual the two terms are added in plain int32: keep each below 2^30.
      if (!l.residual.empty() && double(bounds[o]) * expected > double(1 << 30))
        fail(where, "channel " + std::to_string(o) + ": the requantized accumulator can exceed 2^30");
    }
    if (!l.residual.empty()) {
      const auto& s_res = tensor_or_fail(model, l.residual, where).scale;
      for (size_t c = 0; c < out; ++c) {
        const double r_expected = s_res[c] / s_out[c] * fine;
        check_multiplier(where + " residual channel " + std::to_string(c), l.residual_multiplier, l.residual_shift,
                         r_expected);
        if (255.0 * r_expected > double(1 << 30)) fail(where, "the residual term can exceed 2^30");
      }
    } else if (l.residual_multiplier != 0 || l.residual_shift != 0) {
      fail(where, "residual multiplier set on a layer without a residual");
    }
  }
}

}  // namespace grconv::quant
