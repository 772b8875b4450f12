#pragma once
// PyTorch checkpoint → GR-ConvNet3 float weights + provenance, the work behind `grconv import`.
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/runtime/format/model_file.hpp"
#include "model/runtime/graph/architecture.hpp"

namespace grconv {

struct ImportedCheckpoint {
  ModelWeights weights;     // complete and validated for the architecture inferred from conv1.weight
  nlohmann::json metadata;  // {"import": {source_file, source_bytes, source_sha256, format, content, ...}}
};

// Missing, extra or mis-shaped tensors, non-finite values and every checkpoint-level problem throw
// grconv::Error naming the source and the problem.
ImportedCheckpoint import_pytorch_checkpoint(std::span<const uint8_t> bytes, const std::string& source_name);
ImportedCheckpoint import_pytorch_checkpoint(const std::string& path);

// The model file `grconv import` writes (kind float32, the provenance as metadata).
ModelFile imported_model_file(const ImportedCheckpoint& imported);

}  // namespace grconv
