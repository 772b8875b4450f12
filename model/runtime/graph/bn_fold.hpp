#pragma once
// Folding eval-mode BatchNorm (eps 1e-5) into the preceding convolution's weight and bias.
#include "model/base/tensor.hpp"
#include "model/runtime/graph/architecture.hpp"

namespace grconv {

inline constexpr float kBatchNormEps = 1e-5f;

struct BatchNorm {
  const Tensor* gamma;
  const Tensor* beta;
  const Tensor* mean;
  const Tensor* var;
};

// y = (x - mean) / sqrt(var + eps) * gamma + beta, applied in place to a [C, H, W] tensor.
void apply_batch_norm(Tensor& x, const BatchNorm& bn);

// Returns {weight, bias} with BN folded in. `transposed` weights are [in, out, k, k].
std::pair<Tensor, Tensor> fold_batch_norm(const Tensor& weight, const Tensor& bias, const BatchNorm& bn,
                                          bool transposed);

struct FoldedLayer {
  LayerSpec spec;
  Tensor weight;  // layout as PyTorch: conv [out, in, k, k], transposed [in, out, k, k]
  Tensor bias;
};

// All layers of the graph with their BN folded, in execution order.
std::vector<FoldedLayer> fold_model(const ModelWeights& weights);

}  // namespace grconv
