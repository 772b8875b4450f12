#include "model/runtime/graph/architecture.hpp"

#include "model/base/error.hpp"
#include "model/base/tensor_limits.hpp"

namespace grconv {

void validate_architecture(const Architecture& arch) {
  if (arch.channels < 1 || arch.channels > kMaxChannelSize)
    throw Error("architecture: channel size C = " + std::to_string(arch.channels) + " out of range [1, " +
                std::to_string(kMaxChannelSize) + "]");
  if (arch.input_channels != 1 && arch.input_channels != 3 && arch.input_channels != 4)
    throw Error("architecture: input channels n = " + std::to_string(arch.input_channels) + " (must be 1, 3 or 4)");
  if (arch.heads != 4) throw Error("architecture: heads = " + std::to_string(arch.heads) + " (must be 4)");
}

std::vector<LayerSpec> layer_table(const Architecture& arch) {
  const int c = arch.channels;
  std::vector<LayerSpec> layers = {
      {"conv1", "bn1", LayerOp::conv, arch.input_channels, c, 9, 1, 4, 0, true},
      {"conv2", "bn2", LayerOp::conv, c, 2 * c, 4, 2, 1, 0, true},
      {"conv3", "bn3", LayerOp::conv, 2 * c, 4 * c, 4, 2, 1, 0, true},
  };
  for (int r = 1; r <= kResidualBlocks; ++r) {
    const std::string p = "res" + std::to_string(r) + ".";
    layers.push_back({p + "conv1", p + "bn1", LayerOp::conv, 4 * c, 4 * c, 3, 1, 1, 0, true});
    layers.push_back({p + "conv2", p + "bn2", LayerOp::conv, 4 * c, 4 * c, 3, 1, 1, 0, false});
  }
  layers.push_back({"conv4", "bn4", LayerOp::conv_transpose, 4 * c, 2 * c, 4, 2, 1, 1, true});
  layers.push_back({"conv5", "bn5", LayerOp::conv_transpose, 2 * c, c, 4, 2, 2, 1, true});
  layers.push_back({"conv6", "", LayerOp::conv_transpose, c, c, 9, 1, 4, 0, false});
  for (const char* head : kHeadNames) layers.push_back({head, "", LayerOp::conv, c, 1, 2, 1, 0, 0, false});
  return layers;
}

std::map<std::string, Shape> expected_tensor_shapes(const Architecture& arch) {
  validate_architecture(arch);
  std::map<std::string, Shape> shapes;
  for (const auto& l : layer_table(arch)) {
    const int64_t k = l.kernel;
    shapes[l.name + ".weight"] = l.op == LayerOp::conv ? Shape{l.out_channels, l.in_channels, k, k}
                                                       : Shape{l.in_channels, l.out_channels, k, k};
    shapes[l.name + ".bias"] = {l.out_channels};
    if (!l.bn.empty())
      for (const char* field : {".weight", ".bias", ".running_mean", ".running_var"})
        shapes[l.bn + field] = {l.out_channels};
  }
  return shapes;
}

const Tensor& ModelWeights::at(const std::string& key) const {
  auto it = tensors.find(key);
  if (it == tensors.end()) throw Error("weights: missing tensor '" + key + "'");
  return it->second;
}

void validate_weights(const ModelWeights& weights) {
  const auto expected = expected_tensor_shapes(weights.arch);
  std::string missing, extra, mismatched;
  for (const auto& [key, shape] : expected) {
    auto it = weights.tensors.find(key);
    if (it == weights.tensors.end()) missing += " " + key;
    else if (it->second.shape != shape || it->second.numel() != shape_numel(shape))
      mismatched += " " + key + " " + shape_to_string(it->second.shape) + " (expected " + shape_to_string(shape) + ")";
  }
  for (const auto& [key, tensor] : weights.tensors)
    if (!expected.count(key)) extra += " " + key;
  std::string message;
  if (!missing.empty()) message += "missing tensors:" + missing + "; ";
  if (!extra.empty()) message += "unexpected tensors:" + extra + "; ";
  if (!mismatched.empty()) message += "wrong shapes:" + mismatched + "; ";
  if (!message.empty()) {
    message.resize(message.size() - 2);
    throw Error("weights do not match GR-ConvNet3 C=" + std::to_string(weights.arch.channels) +
                " n=" + std::to_string(weights.arch.input_channels) + ": " + message);
  }
}

Architecture infer_architecture(const std::map<std::string, Tensor>& tensors) {
  auto it = tensors.find("conv1.weight");
  if (it == tensors.end()) throw Error("weights: no 'conv1.weight' to infer the architecture from");
  if (it->second.shape.size() != 4) throw Error("weights: conv1.weight is not 4-D");
  Architecture arch;
  arch.channels = int(it->second.shape[0]);
  arch.input_channels = int(it->second.shape[1]);
  validate_architecture(arch);
  return arch;
}

int64_t parameter_count(const Architecture& arch) {
  int64_t n = 0;
  for (const auto& [key, shape] : expected_tensor_shapes(arch)) {
    if (key.ends_with("running_mean") || key.ends_with("running_var")) continue;
    n += shape_numel(shape);
  }
  return n;
}

}  // namespace grconv
