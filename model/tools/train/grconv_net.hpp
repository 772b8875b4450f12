#pragma once
// GR-ConvNet3 in LibTorch for training, module for module the reference's layer table
// (model/runtime/graph/architecture.hpp), so its parameters map 1:1 onto the state_dict names of ModelWeights.
// One deliberate difference in form, not in maths: conv6 (a stride-1 9×9 transposed convolution) is held as
// the equivalent plain convolution with the kernel flipped and in/out swapped (padding k−1−p = 4), because
// LibTorch's stride-1 transposed convolution runs through a slow im2col path on CPU; export and import
// convert between the two forms exactly.
#include <array>

#include <torch/torch.h>

#include "model/runtime/graph/architecture.hpp"

namespace grconv::train {

struct ResidualBlockImpl : torch::nn::Module {
  explicit ResidualBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
};
TORCH_MODULE(ResidualBlock);

struct GrConvNetImpl : torch::nn::Module {
  // dropout_prob > 0: an independent dropout mask before each head while training (the reference's
  // --use-dropout 1 --dropout-prob 0.1); identity in eval mode.
  GrConvNetImpl(const Architecture& arch, double dropout_prob);

  // x: [B, n, H, W] (H, W multiples of 4) → pos, cos, sin, width, each [B, 1, H, W].
  std::array<torch::Tensor, 4> forward(const torch::Tensor& x);

  const Architecture& arch() const { return arch_; }

  // Parameters and BatchNorm running statistics as ModelWeights under the reference's state_dict names.
  ModelWeights export_weights() const;
  // The reverse (e.g. starting from an imported checkpoint); throws grconv::Error on a mismatch.
  void import_weights(const ModelWeights& weights);

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, bn3{nullptr}, bn4{nullptr}, bn5{nullptr};
  std::array<ResidualBlock, kResidualBlocks> res{nullptr, nullptr, nullptr, nullptr, nullptr};
  torch::nn::ConvTranspose2d conv4{nullptr}, conv5{nullptr};
  torch::nn::Conv2d conv6{nullptr};  // plain-convolution form of the reference's ConvTranspose2d conv6
  std::array<torch::nn::Conv2d, 4> heads{nullptr, nullptr, nullptr, nullptr};  // pos, cos, sin, width
  std::array<torch::nn::Dropout, 4> dropouts{nullptr, nullptr, nullptr, nullptr};

 private:
  Architecture arch_;
  double dropout_prob_;
};
TORCH_MODULE(GrConvNet);

// The reference's initialisation: xavier_uniform_(gain 1) on every convolution weight (biases and
// BatchNorm keep the framework defaults). Draws from torch's global generator (torch::manual_seed).
void reference_init(GrConvNetImpl& net);

}  // namespace grconv::train
