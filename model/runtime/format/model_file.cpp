#include "model/runtime/format/model_file.hpp"

#include <cstring>
#include <fstream>

#include "model/base/error.hpp"
#include "model/base/tensor_limits.hpp"
#include "model/runtime/format/crc32.hpp"

namespace grconv {
namespace {

// Fixed 64-byte header; see docs/model-format.md.
constexpr size_t kHeaderSize = 64;
constexpr size_t kAlign = 64;
constexpr size_t kMaxTensors = 4096;

struct Writer {
  std::vector<uint8_t> bytes;
  template <typename T>
  void put(T v) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // little-endian hosts only (x86-64, aarch64)
    bytes.insert(bytes.end(), raw, raw + sizeof(T));
  }
  void put_bytes(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  void align() { bytes.resize((bytes.size() + kAlign - 1) / kAlign * kAlign, 0); }
  template <typename T>
  void patch(size_t at, T v) {
    std::memcpy(bytes.data() + at, &v, sizeof(T));
  }
};

struct Reader {
  std::span<const uint8_t> bytes;
  size_t pos = 0;
  const std::string& what;
  template <typename T>
  T get(const char* field) {
    if (bytes.size() - pos < sizeof(T) || pos > bytes.size()) throw Error(what + ": truncated while reading " + field);
    T v;
    std::memcpy(&v, bytes.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
};

}  // namespace

std::vector<uint8_t> serialize_model_file(const ModelFile& model) {
  validate_architecture(model.arch);
  Writer w;
  w.put_bytes(kModelMagic, 8);
  w.put<uint32_t>(kModelFormatVersion);
  w.put<uint32_t>(kHeaderSize);
  w.put<uint32_t>(uint32_t(model.kind));
  w.put<uint32_t>(uint32_t(model.arch.channels));
  w.put<uint32_t>(uint32_t(model.arch.input_channels));
  w.put<uint32_t>(uint32_t(model.arch.heads));
  w.put<uint32_t>(uint32_t(model.tensors.size()));
  const std::string meta = model.metadata.dump();
  w.put<uint32_t>(uint32_t(meta.size()));
  const size_t table_offset_at = w.bytes.size();
  w.put<uint64_t>(0);  // table offset
  w.put<uint64_t>(0);  // data offset
  w.put<uint64_t>(0);  // file size
  w.bytes.resize(kHeaderSize, 0);

  const size_t table_offset = w.bytes.size();
  std::vector<size_t> offset_slots;
  uint64_t data_cursor = 0;
  for (const auto& [name, t] : model.tensors) {
    if (name.empty() || name.size() > 255) throw Error("model file: bad tensor name '" + name + "'");
    w.put<uint16_t>(uint16_t(name.size()));
    w.put_bytes(name.data(), name.size());
    w.put<uint8_t>(uint8_t(t.dtype));
    w.put<uint8_t>(uint8_t(t.shape.size()));
    for (int64_t d : t.shape) w.put<uint64_t>(uint64_t(d));
    w.put<uint64_t>(data_cursor);
    w.put<uint64_t>(t.bytes.size());
    data_cursor += (t.bytes.size() + kAlign - 1) / kAlign * kAlign;
  }
  w.put_bytes(meta.data(), meta.size());
  w.align();
  const size_t data_offset = w.bytes.size();
  for (const auto& [name, t] : model.tensors) {
    w.put_bytes(t.bytes.data(), t.bytes.size());
    w.align();
  }
  const uint64_t file_size = w.bytes.size() + 4;
  w.patch<uint64_t>(table_offset_at, table_offset);
  w.patch<uint64_t>(table_offset_at + 8, data_offset);
  w.patch<uint64_t>(table_offset_at + 16, file_size);
  w.put<uint32_t>(crc32(w.bytes.data(), w.bytes.size()));
  return w.bytes;
}

void write_model_file(const std::string& path, const ModelFile& model) {
  const auto bytes = serialize_model_file(model);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write model file '" + path + "'");
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw Error("write failed for model file '" + path + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename '" + tmp + "' to '" + path + "'");
}

ModelFile parse_model_file(std::span<const uint8_t> bytes, const std::string& what) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kModelMagic, 8) != 0)
    throw Error(what + ": not a grconv model file (bad magic; PyTorch checkpoints need `grconv import`)");
  Reader r{bytes, 8, what};
  const auto version = r.get<uint32_t>("version");
  if (version != kModelFormatVersion)
    throw Error(what + ": unsupported model format version " + std::to_string(version) + " (this build reads " +
                std::to_string(kModelFormatVersion) + ")");
  const auto header_size = r.get<uint32_t>("header size");
  if (header_size != kHeaderSize) throw Error(what + ": bad header size " + std::to_string(header_size));
  ModelFile model;
  const auto kind = r.get<uint32_t>("kind");
  if (kind > 1) throw Error(what + ": unknown model kind " + std::to_string(kind));
  model.kind = ModelKind(kind);
  model.arch.channels = int(r.get<uint32_t>("channels"));
  model.arch.input_channels = int(r.get<uint32_t>("input channels"));
  model.arch.heads = int(r.get<uint32_t>("heads"));
  const auto tensor_count = r.get<uint32_t>("tensor count");
  const auto meta_size = r.get<uint32_t>("metadata size");
  const auto table_offset = r.get<uint64_t>("table offset");
  const auto data_offset = r.get<uint64_t>("data offset");
  const auto file_size = r.get<uint64_t>("file size");
  if (bytes.size() < file_size)
    throw Error(what + ": truncated (" + std::to_string(bytes.size()) + " of " + std::to_string(file_size) + " bytes)");
  if (bytes.size() > file_size)
    throw Error(what + ": " + std::to_string(bytes.size() - file_size) + " trailing bytes after the model");
  uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + file_size - 4, 4);
  if (crc32(bytes.data(), file_size - 4) != stored_crc) throw Error(what + ": corrupt (CRC-32 mismatch)");
  try {
    validate_architecture(model.arch);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  if (tensor_count > kMaxTensors) throw Error(what + ": implausible tensor count " + std::to_string(tensor_count));
  if (table_offset != kHeaderSize || data_offset > file_size) throw Error(what + ": bad section offsets");

  r.pos = table_offset;
  for (uint32_t i = 0; i < tensor_count; ++i) {
    const auto name_len = r.get<uint16_t>("tensor name length");
    if (name_len == 0 || r.pos + name_len > bytes.size()) throw Error(what + ": bad tensor name in table");
    std::string name(reinterpret_cast<const char*>(bytes.data() + r.pos), name_len);
    r.pos += name_len;
    NpyArray t;
    const auto dtype = r.get<uint8_t>("tensor dtype");
    if (dtype > uint8_t(NpyDtype::boolean)) throw Error(what + ": tensor '" + name + "' has unknown dtype");
    t.dtype = NpyDtype(dtype);
    const auto rank = r.get<uint8_t>("tensor rank");
    if (rank > 8) throw Error(what + ": tensor '" + name + "' has rank " + std::to_string(rank));
    for (int d = 0; d < rank; ++d) {
      const auto dim = r.get<uint64_t>("tensor dims");
      if (dim > (uint64_t(1) << 32)) throw Error(what + ": tensor '" + name + "' has absurd dimension");
      t.shape.push_back(int64_t(dim));
    }
    // The product of the non-zero dimensions, bounded before it can overflow: shape_numel multiplies every
    // dimension in order, so (2^32, 2^32, 0) would overflow int64 before the 0 is reached.
    uint64_t elements = 1;
    for (int64_t d : t.shape) {
      if (d == 0) continue;
      if (elements > uint64_t(kMaxTensorElements) / uint64_t(d))
        throw Error(what + ": tensor '" + name + "' has shape " + shape_to_string(t.shape) + ", more than the " +
                    std::to_string(kMaxTensorElements) + " elements of the largest supported GR-ConvNet3 tensor");
      elements *= uint64_t(d);
    }
    const auto offset = r.get<uint64_t>("tensor offset");
    const auto nbytes = r.get<uint64_t>("tensor size");
    if (nbytes != uint64_t(shape_numel(t.shape)) * t.item_size())
      throw Error(what + ": tensor '" + name + "' size " + std::to_string(nbytes) + " does not match its shape " +
                  shape_to_string(t.shape));
    if (offset > file_size || nbytes > file_size - 4 - data_offset || data_offset + offset + nbytes > file_size - 4)
      throw Error(what + ": tensor '" + name + "' lies outside the file");
    const auto* p = bytes.data() + data_offset + offset;
    t.bytes.assign(p, p + nbytes);
    if (!model.tensors.emplace(name, std::move(t)).second) throw Error(what + ": duplicate tensor '" + name + "'");
  }
  if (r.pos + meta_size > data_offset) throw Error(what + ": metadata block overruns the data section");
  const std::string meta(reinterpret_cast<const char*>(bytes.data() + r.pos), meta_size);
  model.metadata = nlohmann::json::parse(meta, nullptr, false);
  if (model.metadata.is_discarded() || !model.metadata.is_object()) throw Error(what + ": metadata is not JSON");
  return model;
}

ModelFile read_model_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open model file '" + path + "'");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_model_file(bytes, path);
}

std::string model_file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  char buf[9];
  // The CRC of the bytes before the stored CRC (a CRC over the whole file is a constant residue).
  const size_t covered = bytes.size() >= 4 ? bytes.size() - 4 : bytes.size();
  std::snprintf(buf, sizeof buf, "%08x", crc32(bytes.data(), covered));
  return buf;
}

ModelFile make_float_model_file(const ModelWeights& weights, nlohmann::json metadata) {
  validate_weights(weights);
  ModelFile file;
  file.kind = ModelKind::float32;
  file.arch = weights.arch;
  file.metadata = std::move(metadata);
  for (const auto& [name, t] : weights.tensors) file.tensors[name] = make_npy(t);
  return file;
}

ModelWeights float_weights_from_model_file(const ModelFile& file) {
  if (file.kind != ModelKind::float32) throw Error("model file holds an int8 model, expected float32");
  ModelWeights w;
  w.arch = file.arch;
  for (const auto& [name, t] : file.tensors) {
    if (t.dtype != NpyDtype::f32) throw Error("model file: tensor '" + name + "' is not float32");
    w.tensors[name] = t.to_float();
  }
  validate_weights(w);
  return w;
}

ModelWeights load_float_weights(const std::string& path) {
  try {
    return float_weights_from_model_file(read_model_file(path));
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (msg.find(path) != std::string::npos) throw;
    throw Error(path + ": " + msg);
  }
}

}  // namespace grconv
