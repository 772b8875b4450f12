#include "model/tools/import/import_checkpoint.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "model/base/error.hpp"
#include "model/tools/import/sha256.hpp"
#include "model/tools/import/torch_checkpoint.hpp"

namespace grconv {

ImportedCheckpoint import_pytorch_checkpoint(std::span<const uint8_t> bytes, const std::string& source_name) {
  TorchCheckpoint ckpt = parse_torch_checkpoint(bytes, source_name);
  ImportedCheckpoint out;
  try {
    out.weights.arch = infer_architecture(ckpt.tensors);
    out.weights.tensors = std::move(ckpt.tensors);
    validate_weights(out.weights);
  } catch (const Error& e) {
    throw Error(source_name + ": " + e.what());
  }
  for (const auto& [key, t] : out.weights.tensors)
    for (float v : t.data)
      if (!std::isfinite(v)) throw Error(source_name + ": tensor '" + key + "' contains NaN or infinity");

  nlohmann::json info = {
      {"tool", "grconv import"},
      {"source_file", std::filesystem::path(source_name).filename().string()},
      {"source_bytes", bytes.size()},
      {"source_sha256", sha256_hex(bytes)},
      {"format", ckpt.container},
      {"content", ckpt.content},
      {"tensors", out.weights.tensors.size()},
      {"skipped", ckpt.skipped},
  };
  if (!ckpt.details.empty()) info["details"] = ckpt.details;
  out.metadata = {{"import", info}};
  return out;
}

ImportedCheckpoint import_pytorch_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open checkpoint '" + path + "'");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return import_pytorch_checkpoint(bytes, path);
}

ModelFile imported_model_file(const ImportedCheckpoint& imported) {
  return make_float_model_file(imported.weights, imported.metadata);
}

}  // namespace grconv
