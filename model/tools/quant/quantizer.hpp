#pragma once
// Float GR-ConvNet3 + calibration ranges → QuantizedModel (docs/quantization.md):
//   activations: uint8 with one zero point per tensor and one scale per tensor (the default) or per channel
//   (per_channel_activations); after a ReLU the zero point is 0 and scale[c] = hi[c]/255; otherwise the
//   shared zero point z is the one that gives the finest scales, scale[c] = max(−lo[c]/z, hi[c]/(255 − z)).
//   The residual stream (conv3, res1 .. res5) shares one per-channel shape so residual multipliers stay
//   per tensor.
//   weights: BN folded, the input tensor's per-channel scales folded in, then int8 symmetric per output
//   channel in [−127, 127] (scale = max|w|/127);
//   bias: round(b / s_w) in int32; multipliers s_w / s_out[o] as Q31 + shift (× 2^8 with a fused residual,
//   whose own multiplier is s_res[c] / s_out[c] × 2^8);
//   conv6 and the four heads (all linear) are composed into one 4-output 10×10 convolution dequantized to
//   float (output_scale = s_w).
#include <nlohmann/json.hpp>

#include "model/tools/quant/calibration.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::quant {

struct QuantizeOptions {
  bool per_channel_activations = false;  // measured: no better on Cornell, much worse under a dataset shift
};

// One tensor's quantization from its channel ranges (lo ≤ 0 ≤ hi). `profile` (optional, one entry per
// channel, > 0) forces scale[c] = α · profile[c].
TensorQuant tensor_quant_from_ranges(const std::vector<TensorRange>& channels, bool relu,
                                     const std::vector<double>* profile = nullptr);

// Throws grconv::Error when a range is unusable or a layer cannot be represented (accumulator bounds).
QuantizedModel quantize_model(const ModelWeights& weights, const CalibrationResult& ranges,
                              nlohmann::json provenance = nlohmann::json::object(),
                              const QuantizeOptions& options = {});

}  // namespace grconv::quant
