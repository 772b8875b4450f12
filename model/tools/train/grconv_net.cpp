#include "model/tools/train/grconv_net.hpp"

#include <cstring>

#include "model/base/error.hpp"

namespace grconv::train {
namespace nn = torch::nn;
namespace {

nn::Conv2d conv(int in, int out, int k, int stride, int pad) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(true));
}
nn::ConvTranspose2d deconv(int in, int out, int k, int stride, int pad, int out_pad) {
  return nn::ConvTranspose2d(
      nn::ConvTranspose2dOptions(in, out, k).stride(stride).padding(pad).output_padding(out_pad).bias(true));
}

Tensor to_tensor(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  Shape shape(c.sizes().begin(), c.sizes().end());
  Tensor out(shape);
  std::memcpy(out.ptr(), c.data_ptr<float>(), sizeof(float) * size_t(out.numel()));
  return out;
}

void copy_into(torch::Tensor& dst, const Tensor& src, const std::string& key) {
  const Shape expected(dst.sizes().begin(), dst.sizes().end());
  if (src.shape != expected)
    throw Error("weights: " + key + " has shape " + shape_to_string(src.shape) + ", the network needs " +
                shape_to_string(expected));
  torch::NoGradGuard no_grad;
  dst.copy_(torch::from_blob(const_cast<float*>(src.ptr()), dst.sizes(), torch::kFloat32));
}

// Reference ConvTranspose2d weight [in, out, k, k] ↔ plain Conv2d weight [out, in, k, k] flipped in space.
torch::Tensor transpose_to_plain(const torch::Tensor& w) { return w.transpose(0, 1).flip({2, 3}).contiguous(); }
torch::Tensor plain_to_transpose(const torch::Tensor& w) { return w.flip({2, 3}).transpose(0, 1).contiguous(); }

}  // namespace

ResidualBlockImpl::ResidualBlockImpl(int channels) {
  conv1 = register_module("conv1", conv(channels, channels, 3, 1, 1));
  bn1 = register_module("bn1", nn::BatchNorm2d(channels));
  conv2 = register_module("conv2", conv(channels, channels, 3, 1, 1));
  bn2 = register_module("bn2", nn::BatchNorm2d(channels));
}

torch::Tensor ResidualBlockImpl::forward(const torch::Tensor& x) {
  const torch::Tensor y = torch::relu(bn1(conv1(x)));
  return bn2(conv2(y)) + x;  // no ReLU after the addition (docs/contract.md, "The network")
}

GrConvNetImpl::GrConvNetImpl(const Architecture& arch, double dropout_prob) : arch_(arch), dropout_prob_(dropout_prob) {
  validate_architecture(arch);
  if (!(dropout_prob >= 0 && dropout_prob < 1)) throw Error("training: dropout probability must be in [0, 1)");
  const int c = arch.channels;
  conv1 = register_module("conv1", conv(arch.input_channels, c, 9, 1, 4));
  bn1 = register_module("bn1", nn::BatchNorm2d(c));
  conv2 = register_module("conv2", conv(c, 2 * c, 4, 2, 1));
  bn2 = register_module("bn2", nn::BatchNorm2d(2 * c));
  conv3 = register_module("conv3", conv(2 * c, 4 * c, 4, 2, 1));
  bn3 = register_module("bn3", nn::BatchNorm2d(4 * c));
  for (int r = 0; r < kResidualBlocks; ++r)
    res[size_t(r)] = register_module("res" + std::to_string(r + 1), ResidualBlock(4 * c));
  conv4 = register_module("conv4", deconv(4 * c, 2 * c, 4, 2, 1, 1));
  bn4 = register_module("bn4", nn::BatchNorm2d(2 * c));
  conv5 = register_module("conv5", deconv(2 * c, c, 4, 2, 2, 1));
  bn5 = register_module("bn5", nn::BatchNorm2d(c));
  conv6 = register_module("conv6", conv(c, c, 9, 1, 9 - 1 - 4));
  for (size_t h = 0; h < 4; ++h) {
    heads[h] = register_module(kHeadNames[h], conv(c, 1, 2, 1, 0));
    dropouts[h] = register_module(std::string("dropout_") + kHeadNames[h],
                                  nn::Dropout(nn::DropoutOptions(dropout_prob)));
  }
}

std::array<torch::Tensor, 4> GrConvNetImpl::forward(const torch::Tensor& input) {
  torch::Tensor x = torch::relu(bn1(conv1(input)));
  x = torch::relu(bn2(conv2(x)));
  x = torch::relu(bn3(conv3(x)));
  for (auto& block : res) x = block(x);
  x = torch::relu(bn4(conv4(x)));
  x = torch::relu(bn5(conv5(x)));
  x = conv6(x);
  std::array<torch::Tensor, 4> out;
  for (size_t h = 0; h < 4; ++h) out[h] = heads[h](dropout_prob_ > 0 ? dropouts[h](x) : x);
  return out;
}

ModelWeights GrConvNetImpl::export_weights() const {
  ModelWeights w;
  w.arch = arch_;
  for (const auto& item : named_parameters(true)) {
    if (item.key() == "conv6.weight") w.tensors["conv6.weight"] = to_tensor(plain_to_transpose(item.value()));
    else w.tensors[item.key()] = to_tensor(item.value());
  }
  for (const auto& item : named_buffers(true))
    if (!item.key().ends_with("num_batches_tracked")) w.tensors[item.key()] = to_tensor(item.value());
  validate_weights(w);
  return w;
}

void GrConvNetImpl::import_weights(const ModelWeights& weights) {
  if (!(weights.arch == arch_))
    throw Error("weights: architecture C=" + std::to_string(weights.arch.channels) +
                " n=" + std::to_string(weights.arch.input_channels) + " does not match the network C=" +
                std::to_string(arch_.channels) + " n=" + std::to_string(arch_.input_channels));
  validate_weights(weights);
  for (auto& item : named_parameters(true)) {
    if (item.key() == "conv6.weight") {
      const Tensor& src = weights.at("conv6.weight");
      torch::Tensor reference = torch::from_blob(const_cast<float*>(src.ptr()),
                                                 std::vector<int64_t>(src.shape.begin(), src.shape.end()),
                                                 torch::kFloat32);
      torch::NoGradGuard no_grad;
      item.value().copy_(transpose_to_plain(reference));
    } else {
      copy_into(item.value(), weights.at(item.key()), item.key());
    }
  }
  for (auto& item : named_buffers(true))
    if (!item.key().ends_with("num_batches_tracked")) copy_into(item.value(), weights.at(item.key()), item.key());
}

void reference_init(GrConvNetImpl& net) {
  torch::NoGradGuard no_grad;
  for (auto& item : net.named_parameters(true)) {
    const std::string& key = item.key();
    if (!key.ends_with(".weight") || item.value().dim() != 4) continue;  // convolutions only, not BatchNorm
    nn::init::xavier_uniform_(item.value(), 1.0);
  }
}

}  // namespace grconv::train
