#pragma once
// GR-ConvNet3 (docs/contract.md, "The network"): the layer table for channel size C and n input channels, and the
// state_dict tensor names and shapes that a set of weights must have (PyTorch's names, our names).
#include <map>
#include <string>
#include <vector>

#include "model/base/tensor.hpp"

namespace grconv {

struct Architecture {
  int channels = 32;       // C
  int input_channels = 4;  // n ∈ {1, 3, 4}: depth, RGB, RGB-D ([depth, r, g, b])
  int heads = 4;           // pos, cos, sin, width

  bool operator==(const Architecture&) const = default;
};

void validate_architecture(const Architecture& arch);  // throws grconv::Error

enum class LayerOp { conv, conv_transpose };

struct LayerSpec {
  std::string name;  // state_dict prefix of the convolution, e.g. "conv1", "res3.conv2", "pos_output"
  std::string bn;    // state_dict prefix of its BatchNorm ("" when none)
  LayerOp op;
  int in_channels, out_channels, kernel, stride, padding, output_padding;
  bool relu;
};

// Every convolution of the graph in execution order (the four heads last).
std::vector<LayerSpec> layer_table(const Architecture& arch);

// state_dict key → shape for every tensor the weights must have (num_batches_tracked excluded).
std::map<std::string, Shape> expected_tensor_shapes(const Architecture& arch);

inline constexpr int kResidualBlocks = 5;
inline constexpr const char* kHeadNames[4] = {"pos_output", "cos_output", "sin_output", "width_output"};

// Float weights keyed by state_dict name.
struct ModelWeights {
  Architecture arch;
  std::map<std::string, Tensor> tensors;

  const Tensor& at(const std::string& key) const;
};

// Missing, extra or mis-shaped tensors → grconv::Error listing them.
void validate_weights(const ModelWeights& weights);

// Infer C and n from conv1.weight ([C, n, 9, 9]).
Architecture infer_architecture(const std::map<std::string, Tensor>& tensors);

int64_t parameter_count(const Architecture& arch);

}  // namespace grconv
