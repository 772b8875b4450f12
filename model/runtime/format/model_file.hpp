#pragma once
// The project's model file (docs/model-format.md): versioned little-endian container holding the
// architecture, a named tensor table (f32 / i8 / u8 / i32 ...), a JSON metadata block (int8 scales,
// zero points, calibration provenance, training provenance) and a CRC-32 over the whole file.
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "model/runtime/graph/architecture.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv {

enum class ModelKind : uint32_t { float32 = 0, int8 = 1 };

inline constexpr char kModelMagic[8] = {'G', 'R', 'C', 'V', 'M', 'O', 'D', 'L'};
inline constexpr uint32_t kModelFormatVersion = 1;

struct ModelFile {
  ModelKind kind = ModelKind::float32;
  Architecture arch;
  nlohmann::json metadata = nlohmann::json::object();
  std::map<std::string, NpyArray> tensors;  // reuses NpyArray: dtype + shape + raw bytes
};

void write_model_file(const std::string& path, const ModelFile& model);
std::vector<uint8_t> serialize_model_file(const ModelFile& model);

// Every failure names what is wrong: bad magic, unsupported version, truncation, CRC mismatch,
// bad tensor table entries, architecture out of range.
ModelFile read_model_file(const std::string& path);
ModelFile parse_model_file(std::span<const uint8_t> bytes, const std::string& what);

// SHA-free short identity for status topics: the file's CRC as 8 hex digits.
std::string model_file_hash(const std::string& path);

// Float weights <-> model file (validated against the architecture both ways).
ModelFile make_float_model_file(const ModelWeights& weights, nlohmann::json metadata = nlohmann::json::object());
ModelWeights float_weights_from_model_file(const ModelFile& file);
ModelWeights load_float_weights(const std::string& path);

}  // namespace grconv
