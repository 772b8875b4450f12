#include "model/runtime/graph/bn_fold.hpp"

#include <cmath>

namespace grconv {

void apply_batch_norm(Tensor& x, const BatchNorm& bn) {
  const int64_t channels = x.dim(0), plane = x.numel() / channels;
  for (int64_t c = 0; c < channels; ++c) {
    const float inv = 1.0f / std::sqrt(bn.var->data[size_t(c)] + kBatchNormEps);
    const float g = bn.gamma->data[size_t(c)], b = bn.beta->data[size_t(c)], m = bn.mean->data[size_t(c)];
    float* p = x.ptr() + c * plane;
    for (int64_t i = 0; i < plane; ++i) p[i] = (p[i] - m) * inv * g + b;
  }
}

std::pair<Tensor, Tensor> fold_batch_norm(const Tensor& weight, const Tensor& bias, const BatchNorm& bn,
                                          bool transposed) {
  Tensor w = weight, b = bias;
  const int64_t out_channels = b.numel();
  const int64_t kk = weight.dim(2) * weight.dim(3);
  const int64_t in_channels = transposed ? weight.dim(0) : weight.dim(1);
  for (int64_t o = 0; o < out_channels; ++o) {
    const double scale = double(bn.gamma->data[size_t(o)]) / std::sqrt(double(bn.var->data[size_t(o)]) + kBatchNormEps);
    b.data[size_t(o)] = float((double(bias.data[size_t(o)]) - bn.mean->data[size_t(o)]) * scale +
                              bn.beta->data[size_t(o)]);
    for (int64_t i = 0; i < in_channels; ++i) {
      const int64_t base = transposed ? (i * out_channels + o) * kk : (o * in_channels + i) * kk;
      for (int64_t k = 0; k < kk; ++k) w.data[size_t(base + k)] = float(double(w.data[size_t(base + k)]) * scale);
    }
  }
  return {std::move(w), std::move(b)};
}

std::vector<FoldedLayer> fold_model(const ModelWeights& weights) {
  validate_weights(weights);
  std::vector<FoldedLayer> out;
  for (const auto& spec : layer_table(weights.arch)) {
    const Tensor& w = weights.at(spec.name + ".weight");
    const Tensor& b = weights.at(spec.name + ".bias");
    if (spec.bn.empty()) {
      out.push_back({spec, w, b});
      continue;
    }
    const BatchNorm bn{&weights.at(spec.bn + ".weight"), &weights.at(spec.bn + ".bias"),
                       &weights.at(spec.bn + ".running_mean"), &weights.at(spec.bn + ".running_var")};
    auto [fw, fb] = fold_batch_norm(w, b, bn, spec.op == LayerOp::conv_transpose);
    out.push_back({spec, std::move(fw), std::move(fb)});
  }
  return out;
}

}  // namespace grconv
