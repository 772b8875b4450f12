#pragma once
// A random but internally consistent int8 GR-ConvNet3 (validate_quantized_model accepts it) for timing runs
// that have no model file: `grconv bench --channels C`, bench_layers. Weights uniform in [−127, 127], scales
// chosen so every activation spreads over its uint8 range (so the timing sees realistic data, not zeros),
// multipliers encoded by the same quantize_multiplier the quantizer uses. No calibration run is needed, so
// it builds in milliseconds for any C.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/int8/fixed_point.hpp"
#include "kernels/int8/int8_ops.hpp"
#include "model/base/error.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::bench {

inline quant::QuantizedModel random_int8_model(int channels, int input_channels = 4, uint32_t seed = 1) {
  namespace k8 = kernels::int8;
  quant::QuantizedModel m;
  m.arch.channels = channels;
  m.arch.input_channels = input_channels;
  m.arch.heads = 4;
  for (const auto& name : quant::int8_tensor_names(m.arch)) {
    const size_t c = size_t(quant::int8_tensor_channels(m.arch, name));
    if (name == "input") {
      m.tensors[name] = {std::vector<double>(c, 1.0 / 64), 128};
      continue;
    }
    const bool relu = quant::int8_tensor_is_relu(m.arch, name);
    m.tensors[name] = {std::vector<double>(c, relu ? 0.02 : 0.04), relu ? 0 : 128};
  }
  m.layers = quant::int8_graph(m.arch);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> weight(-127, 127), bias(-2000, 2000);
  for (auto& l : m.layers) {
    const int taps = l.kernel * l.kernel * l.in_channels;
    const size_t out = size_t(l.out_channels);
    l.weights.resize(out * size_t(taps));
    for (auto& w : l.weights) w = int8_t(weight(rng));
    // A random ±127 weight against inputs spread over ±128 steps gives |acc| ≈ √taps · 127 · 74; the
    // accumulator scale (weight_scale) is chosen so that outputs land at about ±40 steps.
    const double typical_acc = std::sqrt(double(taps)) * 127.0 * 74.0;
    l.bias.clear(), l.weight_scale.clear(), l.multiplier.clear(), l.shift.clear(), l.output_scale.clear();
    for (size_t o = 0; o < out; ++o) l.bias.push_back(bias(rng));
    if (l.kind == quant::QLayerKind::heads) {
      for (size_t o = 0; o < out; ++o) {
        l.weight_scale.push_back(float(1.0 / typical_acc));
        l.output_scale.push_back(l.weight_scale.back());
      }
      continue;
    }
    const auto& s_out = m.tensors.at(l.output).scale;
    const double fine = l.residual.empty() ? 1.0 : double(1 << k8::kResidualFineBits);
    for (size_t o = 0; o < out; ++o) {
      l.weight_scale.push_back(float(40.0 * s_out[o] / typical_acc));
      k8::QuantizedMultiplier q;
      if (!k8::quantize_multiplier(double(l.weight_scale.back()) / s_out[o] * fine, q))
        throw Error("random int8 model: multiplier out of range for " + l.name);
      l.multiplier.push_back(q.multiplier);
      l.shift.push_back(q.shift);
    }
    if (!l.residual.empty()) {
      k8::QuantizedMultiplier q;
      if (!k8::quantize_multiplier(m.tensors.at(l.residual).scale[0] / s_out[0] * fine, q))
        throw Error("random int8 model: residual multiplier out of range for " + l.name);
      l.residual_multiplier = q.multiplier;
      l.residual_shift = q.shift;
    }
  }
  m.provenance = {{"source", "random weights (timing only)"}, {"seed", seed}};
  quant::validate_quantized_model(m);
  return m;
}

}  // namespace grconv::bench
