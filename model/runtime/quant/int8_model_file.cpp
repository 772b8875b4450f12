#include "model/runtime/quant/int8_model_file.hpp"

#include <cstring>
#include <set>

#include "model/base/json_checked.hpp"
#include "model/base/error.hpp"

namespace grconv::quant {
namespace {

template <typename T>
NpyArray make_array(NpyDtype dtype, Shape shape, const std::vector<T>& values) {
  NpyArray a;
  a.dtype = dtype;
  a.shape = std::move(shape);
  a.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
  return a;
}

struct TensorReader {
  const ModelFile& file;
  std::set<std::string> used;

  template <typename T>
  std::vector<T> get(const std::string& name, NpyDtype dtype, const Shape& shape) {
    auto it = file.tensors.find(name);
    if (it == file.tensors.end()) throw Error("int8 model: missing tensor '" + name + "'");
    const NpyArray& a = it->second;
    if (a.dtype != dtype) throw Error("int8 model: tensor '" + name + "' has the wrong dtype");
    if (a.shape != shape)
      throw Error("int8 model: tensor '" + name + "' has shape " + shape_to_string(a.shape) + ", expected " +
                  shape_to_string(shape));
    if (a.bytes.size() != size_t(shape_numel(shape)) * sizeof(T))
      throw Error("int8 model: tensor '" + name + "' has the wrong byte size");
    std::vector<T> v(size_t(shape_numel(shape)));
    if (!v.empty()) std::memcpy(v.data(), a.bytes.data(), a.bytes.size());
    used.insert(name);
    return v;
  }
};

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Error("int8 model: metadata " + where + " lacks '" + key + "'");
  return j.at(key);
}

int32_t integer(const nlohmann::json& j, const char* key, const std::string& where) {
  member(j, key, where);  // a missing member reads "lacks", as for the other members
  return json::integer<int32_t>(j, key, "int8 model: metadata " + where);
}

}  // namespace

ModelFile make_int8_model_file(const QuantizedModel& model) {
  validate_quantized_model(model);
  ModelFile f;
  f.kind = ModelKind::int8;
  f.arch = model.arch;
  nlohmann::json q;
  q["version"] = kInt8FormatVersion;
  nlohmann::json tensors = nlohmann::json::object();
  for (const auto& [name, t] : model.tensors) {
    tensors[name] = {{"zero_point", t.zero_point}};
    f.tensors["activation." + name + ".scale"] = make_array(NpyDtype::f64, {int64_t(t.scale.size())}, t.scale);
  }
  q["tensors"] = tensors;
  nlohmann::json residual = nlohmann::json::object();
  for (const auto& l : model.layers)
    if (!l.residual.empty()) residual[l.name] = {{"multiplier", l.residual_multiplier}, {"shift", l.residual_shift}};
  q["residual"] = residual;
  q["calibration"] = model.provenance;
  f.metadata["int8"] = q;
  if (!model.decode.empty()) f.metadata["decode"] = model.decode;

  for (const auto& l : model.layers) {
    const int64_t out = l.out_channels, k = l.kernel;
    f.tensors[l.name + ".weight_q"] = make_array(NpyDtype::i8, {out, k, k, l.in_channels}, l.weights);
    f.tensors[l.name + ".bias_q"] = make_array(NpyDtype::i32, {out}, l.bias);
    f.tensors[l.name + ".weight_scale"] = make_array(NpyDtype::f32, {out}, l.weight_scale);
    if (l.kind == QLayerKind::heads) {
      f.tensors[l.name + ".output_scale"] = make_array(NpyDtype::f32, {out}, l.output_scale);
    } else {
      f.tensors[l.name + ".multiplier"] = make_array(NpyDtype::i32, {out}, l.multiplier);
      f.tensors[l.name + ".shift"] = make_array(NpyDtype::i32, {out}, l.shift);
    }
  }
  return f;
}

QuantizedModel int8_model_from_file(const ModelFile& file) {
  if (file.kind != ModelKind::int8) throw Error("model file holds a float32 model, expected int8");
  QuantizedModel m;
  m.arch = file.arch;
  const auto& q = member(file.metadata, "int8", "");
  const int version = integer(q, "version", "int8");
  if (version != kInt8FormatVersion)
    throw Error("int8 model: unsupported int8 format version " + std::to_string(version) + " (this build reads " +
                std::to_string(kInt8FormatVersion) + ")");
  const auto& tensors = member(q, "tensors", "int8");
  if (!tensors.is_object()) throw Error("int8 model: metadata int8.tensors is not an object");
  TensorReader r{file, {}};
  for (const auto& name : int8_tensor_names(m.arch)) {
    const std::string where = "int8.tensors";
    const auto& t = member(tensors, name.c_str(), where);
    m.tensors[name] = {r.get<double>("activation." + name + ".scale", NpyDtype::f64,
                                     {int8_tensor_channels(m.arch, name)}),
                       integer(t, "zero_point", where + "." + name)};
  }
  for (const auto& [name, t] : tensors.items())
    if (!m.tensors.count(name)) throw Error("int8 model: metadata names an unknown tensor '" + name + "'");
  if (q.contains("calibration")) m.provenance = q.at("calibration");
  if (file.metadata.contains("decode")) m.decode = file.metadata.at("decode");
  const auto& residual = member(q, "residual", "int8");
  m.layers = int8_graph(m.arch);
  for (auto& l : m.layers) {
    const int64_t out = l.out_channels, k = l.kernel;
    l.weights = r.get<int8_t>(l.name + ".weight_q", NpyDtype::i8, {out, k, k, l.in_channels});
    l.bias = r.get<int32_t>(l.name + ".bias_q", NpyDtype::i32, {out});
    l.weight_scale = r.get<float>(l.name + ".weight_scale", NpyDtype::f32, {out});
    if (l.kind == QLayerKind::heads) {
      l.output_scale = r.get<float>(l.name + ".output_scale", NpyDtype::f32, {out});
    } else {
      l.multiplier = r.get<int32_t>(l.name + ".multiplier", NpyDtype::i32, {out});
      l.shift = r.get<int32_t>(l.name + ".shift", NpyDtype::i32, {out});
    }
    if (!l.residual.empty()) {
      const auto& rj = member(residual, l.name.c_str(), "int8.residual");
      l.residual_multiplier = integer(rj, "multiplier", "int8.residual." + l.name);
      l.residual_shift = integer(rj, "shift", "int8.residual." + l.name);
    }
  }
  for (const auto& [name, t] : file.tensors)
    if (!r.used.count(name)) throw Error("int8 model: unexpected tensor '" + name + "'");
  validate_quantized_model(m);
  return m;
}

QuantizedModel load_int8_model(const std::string& path) {
  try {
    return int8_model_from_file(read_model_file(path));
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (msg.find(path) != std::string::npos) throw;
    throw Error(path + ": " + msg);
  }
}

void save_int8_model(const std::string& path, const QuantizedModel& model) {
  write_model_file(path, make_int8_model_file(model));
}

}  // namespace grconv::quant
