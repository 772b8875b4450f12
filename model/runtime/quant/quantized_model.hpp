#pragma once
// The int8 GR-ConvNet3 as numbers: per-layer int8 weights (OHWI), int32 biases, fixed-point multipliers,
// per-tensor activation scales and zero points, and where they came from. The graph wiring is fixed by the
// architecture (int8_graph); the quantizer fills the numbers, the model file stores them, the executor runs
// them through the kernel table (semantics: kernels/int8/int8_ops.hpp).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/runtime/graph/architecture.hpp"

namespace grconv::quant {

// real value of channel c = scale[c] · (q − zero_point): one scale per channel, one zero point per tensor
// (the kernels' contract). Per-channel scales cost nothing at run time: the quantizer folds a tensor's
// scales into the weights of every layer that reads it.
struct TensorQuant {
  std::vector<double> scale;
  int32_t zero_point = 0;
};

enum class QLayerKind { conv, conv_transpose, heads };
const char* to_string(QLayerKind kind);

struct QuantizedLayer {
  // Wiring and geometry (from int8_graph).
  std::string name;  // "conv1", "res1.conv1", ..., "conv5", "heads"
  QLayerKind kind = QLayerKind::conv;
  int in_channels = 0, out_channels = 0, kernel = 1, stride = 1, padding = 0, output_padding = 0;
  bool relu = false;
  std::string input, output;  // tensor names; heads write the float maps (output "")
  std::string residual;       // tensor added in the output stage ("" = none)

  // Numbers (from the quantizer or the model file).
  std::vector<int8_t> weights;      // [out][k][k][in], in [−127, 127]
  std::vector<int32_t> bias;        // [out], accumulator units
  std::vector<int32_t> multiplier;  // [out] (conv, conv_transpose)
  std::vector<int32_t> shift;       // [out]
  std::vector<float> weight_scale;  // [out]: real accumulator of channel o = weight_scale[o] · acc
                                    // (the weights with the input's per-channel scales folded in)
  std::vector<float> output_scale;  // [out] (heads): real output = output_scale · acc (= weight_scale)
  int32_t residual_multiplier = 0, residual_shift = 0;  // per tensor (residual scale[c] / out scale[c] × 2^8)
};

struct QuantizedModel {
  Architecture arch;
  std::map<std::string, TensorQuant> tensors;            // every int8 activation, "input" included
  std::vector<QuantizedLayer> layers;                    // execution order
  nlohmann::json provenance = nlohmann::json::object();  // calibration method, source, frames, float model
  nlohmann::json decode = nlohmann::json::object();      // the float model's decode block (width_scale), carried
};

// The int8 graph of an architecture: layers in execution order with geometry and wiring, no numbers.
// conv1..conv3, res<r>.conv1 (→ res<r>.mid), res<r>.conv2 (→ res<r>, residual = block input), conv4, conv5
// (transposed), heads: conv6 (linear) and the four 2×2 heads (linear) composed into one 4-output 10×10
// convolution of conv5's output, dequantized to float. The composition is exact in real arithmetic, needs
// 4·C·100 instead of C·C·81 + 4·C·4 MACs per pixel, and removes the quantization of conv6's output, the
// largest single error source of the unfused graph (docs/quantization.md).
std::vector<QuantizedLayer> int8_graph(const Architecture& arch);

// Activation tensor names in production order, "input" first.
std::vector<std::string> int8_tensor_names(const Architecture& arch);

// True when the tensor comes out of a ReLU (its range starts at 0, zero point 0).
bool int8_tensor_is_relu(const Architecture& arch, const std::string& tensor);

int int8_tensor_channels(const Architecture& arch, const std::string& tensor);

// The tensors joined by residual adds (conv3, res1 .. res5): their per-channel scales must have one common
// shape (scale[c] = α_tensor · k[c]) so that every residual multiplier is a single number per tensor.
std::vector<std::string> residual_stream_tensors(const Architecture& arch);

// Checks a model's numbers for internal consistency: array sizes, weight range, zero points, multipliers
// that match the scales (within rounding), accumulator bounds that keep every int32 sum exact. Throws
// grconv::Error naming the layer and the problem.
void validate_quantized_model(const QuantizedModel& model);

// Recomputes the per-channel worst-case |accumulator| (|bias| + 255 · Σ|w|) of a layer.
std::vector<int64_t> accumulator_bounds(const QuantizedLayer& layer);

}  // namespace grconv::quant
