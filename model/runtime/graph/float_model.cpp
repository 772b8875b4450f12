#include "model/runtime/graph/float_model.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/conv/conv_f32_ref.hpp"
#include "model/base/error.hpp"

namespace grconv {

std::pair<int, int> validate_network_input(const Tensor& input, const Architecture& arch) {
  Shape s = input.shape;
  if (s.size() == 4) {
    if (s[0] != 1) throw Error("network input: batch size " + std::to_string(s[0]) + " (only 1 is supported)");
    s.erase(s.begin());
  }
  if (s.size() != 3) throw Error("network input: shape " + shape_to_string(input.shape) + " is not [n, H, W]");
  if (s[0] != arch.input_channels)
    throw Error("network input: " + std::to_string(s[0]) + " channels, the model takes " +
                std::to_string(arch.input_channels));
  if (s[1] < 8 || s[2] < 8 || s[1] % 4 || s[2] % 4 || s[1] > 4096 || s[2] > 4096)
    throw Error("network input: size " + std::to_string(s[1]) + "x" + std::to_string(s[2]) +
                " (must be multiples of 4, 8..4096)");
  if (input.numel() != shape_numel(input.shape)) throw Error("network input: data size does not match shape");
  for (float v : input.data)
    if (!std::isfinite(v)) throw Error("network input: contains NaN or infinity");
  return {int(s[1]), int(s[2])};
}

Tensor run_float_layer(const FoldedLayer& layer, const Tensor& input) {
  const auto& spec = layer.spec;
  const int h = int(input.dim(0) == spec.in_channels ? input.dim(1) : 0), w = int(input.dim(2));
  if (input.dim(0) != spec.in_channels) throw Error("layer " + spec.name + ": wrong input channel count");
  Tensor out;
  if (spec.op == LayerOp::conv) {
    kernels::Conv2dShape s;
    s.in_channels = spec.in_channels, s.in_h = h, s.in_w = w;
    s.out_channels = spec.out_channels, s.kernel_h = s.kernel_w = spec.kernel, s.stride = spec.stride;
    s.pad_top = s.pad_left = s.pad_bottom = s.pad_right = spec.padding;
    out = Tensor({spec.out_channels, s.out_h(), s.out_w()});
    kernels::conv2d_f32_ref(s, input.ptr(), layer.weight.ptr(), layer.bias.ptr(), out.ptr());
  } else {
    kernels::ConvTranspose2dShape s;
    s.in_channels = spec.in_channels, s.in_h = h, s.in_w = w;
    s.out_channels = spec.out_channels, s.kernel = spec.kernel, s.stride = spec.stride;
    s.padding = spec.padding, s.output_padding = spec.output_padding;
    out = Tensor({spec.out_channels, s.out_h(), s.out_w()});
    kernels::conv_transpose2d_f32_ref(s, input.ptr(), layer.weight.ptr(), layer.bias.ptr(), out.ptr());
  }
  if (spec.relu)
    for (float& v : out.data) v = std::max(v, 0.0f);
  return out;
}

FloatModel::FloatModel(const ModelWeights& weights) : arch_(weights.arch), layers_(fold_model(weights)) {}

NetworkOutputs FloatModel::forward(const Tensor& input, const Observer& observer) const {
  const auto [h, w] = validate_network_input(input, arch_);
  Tensor x = input;
  x.shape = {arch_.input_channels, h, w};
  auto notify = [&](const std::string& stage, const Tensor& t) {
    if (observer) observer(stage, t);
  };
  size_t li = 0;
  for (const char* stage : {"conv1", "conv2", "conv3"}) {
    x = run_float_layer(layers_[li++], x);
    notify(stage, x);
  }
  for (int r = 1; r <= kResidualBlocks; ++r) {
    Tensor y = run_float_layer(layers_[li++], x);
    y = run_float_layer(layers_[li++], y);
    for (size_t i = 0; i < y.data.size(); ++i) y.data[i] += x.data[i];  // no ReLU after the add
    x = std::move(y);
    notify("res" + std::to_string(r), x);
  }
  for (const char* stage : {"conv4", "conv5", "conv6"}) {
    x = run_float_layer(layers_[li++], x);
    notify(stage, x);
  }
  NetworkOutputs out;
  Tensor* maps[4] = {&out.pos, &out.cos, &out.sin, &out.width};
  for (auto* m : maps) {
    *m = run_float_layer(layers_[li++], x);
    m->shape = {m->dim(1), m->dim(2)};
  }
  return out;
}

}  // namespace grconv
