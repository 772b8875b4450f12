#pragma once
// The float32 GR-ConvNet3 executor: plain and readable, the oracle for the int8 path.
#include <functional>
#include <string>

#include "model/runtime/graph/bn_fold.hpp"

namespace grconv {

// The four raw network maps, each [H, W] (H, W = the input size).
struct NetworkOutputs {
  Tensor pos, cos, sin, width;
};

class FloatModel {
 public:
  explicit FloatModel(const ModelWeights& weights);

  const Architecture& arch() const { return arch_; }
  const std::vector<FoldedLayer>& layers() const { return layers_; }

  // Called after each stage: conv1, conv2, conv3, res1..res5, conv4, conv5, conv6.
  using Observer = std::function<void(const std::string& stage, const Tensor& activation)>;

  // input: [n, H, W] or [1, n, H, W], H and W positive multiples of 4; throws grconv::Error otherwise.
  NetworkOutputs forward(const Tensor& input, const Observer& observer = {}) const;

 private:
  Architecture arch_;
  std::vector<FoldedLayer> layers_;
};

// Shape checks shared by every executor: returns {H, W}.
std::pair<int, int> validate_network_input(const Tensor& input, const Architecture& arch);

// Runs one folded layer on a [C, H, W] tensor (optionally ReLU as in its spec).
Tensor run_float_layer(const FoldedLayer& layer, const Tensor& input);

}  // namespace grconv
