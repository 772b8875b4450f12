#pragma once
// Test-only writers that produce PyTorch checkpoints byte for byte the way torch.save lays them out
// (no Python here): a small pickle emitter, and a saver for the legacy (< 1.6) and zip (>= 1.6) containers
// holding either a full GR-ConvNet module or its state_dict, optionally with strided / offset / view tensors.
#include <zip.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/runtime/graph/architecture.hpp"

namespace grconv::testing {

class PickleWriter {
 public:
  std::vector<uint8_t> bytes;

  PickleWriter& op(uint8_t o) {
    bytes.push_back(o);
    return *this;
  }
  PickleWriter& raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
    return *this;
  }
  template <typename T>
  PickleWriter& le(T v) {
    return raw(&v, sizeof v);
  }
  PickleWriter& proto(int v = 2) { return op(0x80).op(uint8_t(v)); }
  PickleWriter& stop() { return op('.'); }
  PickleWriter& mark() { return op('('); }
  PickleWriter& tuple() { return op('t'); }
  PickleWriter& empty_tuple() { return op(')'); }
  PickleWriter& empty_dict() { return op('}'); }
  PickleWriter& empty_list() { return op(']'); }
  PickleWriter& setitems() { return op('u'); }
  PickleWriter& appends() { return op('e'); }
  PickleWriter& reduce() { return op('R'); }
  PickleWriter& newobj() { return op(0x81); }
  PickleWriter& build() { return op('b'); }
  PickleWriter& persid() { return op('Q'); }
  PickleWriter& none() { return op('N'); }
  PickleWriter& boolean(bool b) { return op(b ? 0x88 : 0x89); }

  // Memoised like pickle.Pickler: BINPUT / LONG_BINPUT after first use, BINGET / LONG_BINGET after that.
  PickleWriter& global(const std::string& module, const std::string& name) {
    const std::string key = module + "\n" + name;
    if (auto it = memo_.find(key); it != memo_.end()) return get(it->second);
    op('c').raw(module.data(), module.size()).op('\n').raw(name.data(), name.size()).op('\n');
    memo_[key] = next_memo_;
    return put();
  }
  PickleWriter& put() {
    if (next_memo_ < 256) op('q').op(uint8_t(next_memo_));
    else op('r').le<uint32_t>(next_memo_);
    ++next_memo_;
    return *this;
  }
  PickleWriter& get(uint32_t index) { return index < 256 ? op('h').op(uint8_t(index)) : op('j').le<uint32_t>(index); }
  PickleWriter& str(const std::string& s) { return op('X').le<uint32_t>(uint32_t(s.size())).raw(s.data(), s.size()); }
  PickleWriter& integer(int64_t v) {
    if (v >= 0 && v < 256) return op('K').op(uint8_t(v));
    if (v >= 0 && v < 65536) return op('M').le<uint16_t>(uint16_t(v));
    if (v >= INT32_MIN && v <= INT32_MAX) return op('J').le<int32_t>(int32_t(v));
    return op(0x8a).op(8).le<int64_t>(v);
  }
  PickleWriter& floating(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    op('G');
    for (int i = 7; i >= 0; --i) op(uint8_t(bits >> (8 * i)));
    return *this;
  }
  PickleWriter& ordered_dict() { return global("collections", "OrderedDict").empty_tuple().reduce().put(); }

 private:
  std::map<std::string, uint32_t> memo_;
  uint32_t next_memo_ = 0;
};

enum class Container { legacy, zip };
enum class Content { module, state_dict };

struct SaveOptions {
  Container container = Container::zip;
  Content content = Content::state_dict;
  bool strided_views = true;        // conv2.weight transposed in storage, bn2.* sharing one storage
  bool num_batches_tracked = true;  // the int64 LongStorage counters torch keeps in every BN
  std::string zip_folder = "archive";
  std::string wrapper_key;                           // non-empty: save {"epoch": 30, wrapper_key: state_dict}
  std::string key_prefix;                            // e.g. "module." as nn.DataParallel saves
  std::string counter_name = "num_batches_tracked";  // name of the int64 BN counter
};

// Writes checkpoints for any set of float tensors keyed by state_dict name.
class TorchSaver {
 public:
  TorchSaver(const std::map<std::string, Tensor>& tensors, SaveOptions options)
      : tensors_(tensors), opt_(std::move(options)) {}

  std::vector<uint8_t> save(const TempDir& tmp) {
    plan_storages();
    PickleWriter p;
    p.proto(2);
    if (!opt_.wrapper_key.empty()) p.empty_dict().put().mark().str("epoch").integer(30).str(opt_.wrapper_key);
    if (opt_.content == Content::state_dict) write_state_dict(p);
    else write_module(p, "", "inference.models.grconvnet3", "GenerativeResnet");
    if (!opt_.wrapper_key.empty()) p.setitems();
    p.stop();
    return opt_.container == Container::legacy ? legacy_file(p.bytes) : zip_file(p.bytes, tmp);
  }

 private:
  struct Storage {
    std::string key;
    bool is_long = false;
    std::vector<uint8_t> data;
    uint64_t numel() const { return data.size() / (is_long ? 8 : 4); }
  };
  struct TensorPlan {
    size_t storage = 0;
    int64_t offset = 0;
    Shape size;
    std::vector<int64_t> stride;
    bool view = false;  // legacy only: reach the data through view_metadata instead of the offset
    uint64_t view_offset = 0, view_numel = 0;
  };

  static std::vector<int64_t> contiguous_strides(const Shape& s) {
    std::vector<int64_t> st(s.size(), 1);
    for (size_t d = s.size(); d-- > 1;) st[d - 1] = st[d] * s[d];
    return st;
  }
  size_t add_storage(std::vector<uint8_t> data, bool is_long) {
    // Keys like torch's legacy ids (memory addresses) and zip ids ("0", "1", ...).
    const std::string key = opt_.container == Container::legacy ? std::to_string(94000000 + 208 * storages_.size())
                                                                : std::to_string(storages_.size());
    storages_.push_back({key, is_long, std::move(data)});
    return storages_.size() - 1;
  }
  static std::vector<uint8_t> bytes_of(const Tensor& t) {
    std::vector<uint8_t> b(t.data.size() * 4);
    std::memcpy(b.data(), t.data.data(), b.size());
    return b;
  }

  void plan_storages() {
    // Views first, so that every storage written is referenced (legacy readers insist on it, as torch does).
    if (opt_.strided_views) {
      if (auto it = tensors_.find("conv2.weight"); it != tensors_.end() && it->second.shape.size() == 4)
        plan_transposed("conv2.weight", it->second);
      if (tensors_.count("bn2.weight") && tensors_.count("bn2.bias") && tensors_.count("bn2.running_mean"))
        plan_shared_bn2();
    }
    for (const auto& [key, t] : tensors_) {
      if (plans_.count(key)) continue;
      plans_[key] = {add_storage(bytes_of(t), false), 0, t.shape, contiguous_strides(t.shape), false, 0, 0};
    }
  }

  // Stored as [in, out, k, k]: the tensor is a transposed view, as after weight.transpose(0, 1).
  void plan_transposed(const std::string& key, const Tensor& t) {
    const int64_t o = t.shape[0], i = t.shape[1], kk = t.shape[2] * t.shape[3];
    std::vector<float> stored(t.data.size());
    for (int64_t a = 0; a < o; ++a)
      for (int64_t b = 0; b < i; ++b)
        for (int64_t k = 0; k < kk; ++k) stored[size_t((b * o + a) * kk + k)] = t.data[size_t((a * i + b) * kk + k)];
    std::vector<uint8_t> bytes(stored.size() * 4);
    std::memcpy(bytes.data(), stored.data(), bytes.size());
    plans_[key] = {add_storage(std::move(bytes), false), 0, t.shape, {kk, o * kk, t.shape[3], 1}, false, 0, 0};
  }

  // One storage [3 unused floats, weight, bias, running_mean]: storage offsets, and for legacy a view slice.
  void plan_shared_bn2() {
    const Tensor& weight = tensors_.at("bn2.weight");
    const Tensor& bias = tensors_.at("bn2.bias");
    const Tensor& mean = tensors_.at("bn2.running_mean");
    std::vector<uint8_t> bytes(12, 0);
    for (const Tensor* part : {&weight, &bias, &mean}) {
      auto b = bytes_of(*part);
      bytes.insert(bytes.end(), b.begin(), b.end());
    }
    const size_t s = add_storage(std::move(bytes), false);
    const int64_t n = weight.numel();
    plans_["bn2.weight"] = {s, 3, weight.shape, {1}, false, 0, 0};
    plans_["bn2.bias"] = {s, 3 + n, bias.shape, {1}, false, 0, 0};
    if (opt_.container == Container::legacy)
      plans_["bn2.bias"] = {s, 0, bias.shape, {1}, true, uint64_t(3 + n), uint64_t(n)};
    plans_["bn2.running_mean"] = {s, 3 + 2 * n, mean.shape, {1}, false, 0, 0};
  }

  void write_tensor(PickleWriter& p, const std::string& key, bool parameter) {
    const TensorPlan& plan = plans_.at(key);
    write_tensor_plan(p, plan, parameter);
  }
  void write_long_counter(PickleWriter& p) {
    std::vector<uint8_t> bytes(8);
    const int64_t count = 30971;
    std::memcpy(bytes.data(), &count, 8);
    write_tensor_plan(p, {add_storage(std::move(bytes), true), 0, {}, {}, false, 0, 0}, false);
  }
  void write_tensor_plan(PickleWriter& p, const TensorPlan& plan, bool parameter) {
    const Storage& s = storages_[plan.storage];
    if (parameter) p.global("torch._utils", "_rebuild_parameter");
    p.global("torch._utils", "_rebuild_tensor_v2").mark();
    p.mark().str("storage").global("torch", s.is_long ? "LongStorage" : "FloatStorage").str(s.key).str("cpu");
    p.integer(int64_t(s.numel()));
    if (opt_.container == Container::legacy) {
      if (plan.view)
        p.mark().str(s.key + "_view").integer(int64_t(plan.view_offset)).integer(int64_t(plan.view_numel)).tuple();
      else p.none();
    }
    p.tuple().put().persid();
    p.integer(plan.offset);
    p.mark();
    for (int64_t d : plan.size) p.integer(d);
    p.tuple();
    p.mark();
    for (int64_t d : plan.stride) p.integer(d);
    p.tuple();
    p.boolean(false).ordered_dict().tuple().reduce().put();
    if (parameter) p.boolean(true).ordered_dict().op(0x87).reduce().put();
  }

  void write_state_dict(PickleWriter& p) {
    p.ordered_dict().mark();
    for (const auto& [key, t] : tensors_) {
      p.str(opt_.key_prefix + key);
      write_tensor(p, key, false);
      if (opt_.num_batches_tracked && key.ends_with("running_var")) {
        p.str(opt_.key_prefix + key.substr(0, key.size() - 11) + opt_.counter_name);
        write_long_counter(p);
      }
    }
    p.setitems();
    // state_dict._metadata, restored by BUILD on the OrderedDict.
    p.empty_dict().str("_metadata").ordered_dict();
    p.mark().str("").empty_dict().str("version").integer(1).op('s').setitems();  // {"": {"version": 1}}
    p.op('s').build();
  }

  static std::string module_class(const std::string& name, std::string& module) {
    module = "torch.nn.modules.conv";
    if (name.rfind("res", 0) == 0 && name.find('.') == std::string::npos) {
      module = "inference.models.grconvnet3";
      return "ResidualBlock";
    }
    const std::string leaf = name.substr(name.rfind('.') + 1);
    if (leaf.rfind("bn", 0) == 0) {
      module = "torch.nn.modules.batchnorm";
      return "BatchNorm2d";
    }
    if (leaf.rfind("dropout", 0) == 0) {
      module = "torch.nn.modules.dropout";
      return "Dropout";
    }
    if (leaf == "conv4" || leaf == "conv5" || leaf == "conv6") return "ConvTranspose2d";
    return "Conv2d";
  }

  // One nn.Module: class via a ('module', ...) persistent id (legacy) or a GLOBAL (zip), NEWOBJ, then BUILD
  // with the attribute dict that holds _parameters, _buffers and _modules.
  void write_module(PickleWriter& p, const std::string& path, const std::string& module, const std::string& cls) {
    if (opt_.container == Container::legacy)
      p.mark().str("module").global(module, cls).str("/home/user/" + cls + ".py").none().tuple().put().persid();
    else p.global(module, cls);
    p.empty_tuple().newobj().put().empty_dict().put().mark();
    p.str("training").boolean(false);
    const std::string prefix = path.empty() ? "" : path + ".";
    std::map<std::string, std::string> params, buffers;  // leaf name → state_dict key
    std::map<std::string, bool> children;
    for (const auto& [key, t] : tensors_) {
      if (!key.starts_with(prefix)) continue;
      const std::string rest = key.substr(prefix.size());
      const size_t dot = rest.find('.');
      if (dot != std::string::npos) children[rest.substr(0, dot)] = true;
      else if (rest.starts_with("running_")) buffers[rest] = key;
      else params[rest] = key;
    }
    if (path.empty())
      for (const char* d : {"dropout_pos", "dropout_cos", "dropout_sin", "dropout_wid"}) children[d] = true;
    p.str("_parameters").ordered_dict().mark();
    for (const auto& [leaf, key] : params) {
      p.str(leaf);
      write_tensor(p, key, true);
    }
    p.setitems();
    p.str("_buffers").ordered_dict().mark();
    for (const auto& [leaf, key] : buffers) {
      p.str(leaf);
      write_tensor(p, key, false);
    }
    if (!buffers.empty() && opt_.num_batches_tracked) {
      p.str(opt_.counter_name);
      write_long_counter(p);
    }
    p.setitems();
    if (opt_.container == Container::zip)  // torch >= 1.6 modules carry this set (protocol 2: set([...]))
      p.str("_non_persistent_buffers_set").global("__builtin__", "set").empty_list().op(0x85).reduce().put();
    p.str("_backward_hooks").ordered_dict();
    p.str("_modules").ordered_dict();
    if (!children.empty()) {
      p.mark();
      for (const auto& [child, unused] : children) {
        p.str(child);
        std::string mod;
        const std::string child_path = prefix + child;
        const std::string child_cls = module_class(child_path, mod);
        write_module(p, child_path, mod, child_cls);
      }
      p.setitems();
    }
    if (path.rfind("dropout", 0) == 0) p.str("p").floating(0.1).str("inplace").boolean(false);
    if (path.empty()) p.str("dropout").integer(1);
    p.setitems().build();
  }

  std::vector<uint8_t> legacy_file(const std::vector<uint8_t>& object) {
    PickleWriter head;
    static const uint8_t magic[10] = {0x6c, 0xfc, 0x9c, 0x46, 0xf9, 0x20, 0x6a, 0xa8, 0x50, 0x19};
    head.proto(2).op(0x8a).op(10).raw(magic, 10).stop();
    head.proto(2).integer(1001).stop();
    head.proto(2).empty_dict().mark().str("protocol_version").integer(1001).str("little_endian").boolean(true);
    head.str("type_sizes").empty_dict().mark().str("short").integer(2).str("int").integer(4).str("long").integer(4);
    head.setitems().setitems().stop();
    std::vector<uint8_t> out = head.bytes;
    out.insert(out.end(), object.begin(), object.end());
    std::vector<const Storage*> sorted;  // torch writes sorted(keys)
    for (const auto& s : storages_) sorted.push_back(&s);
    std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->key < b->key; });
    PickleWriter keys;
    keys.proto(2).empty_list().put().mark();
    for (const auto* s : sorted) keys.str(s->key);
    keys.appends().stop();
    out.insert(out.end(), keys.bytes.begin(), keys.bytes.end());
    for (const auto* s : sorted) {
      const uint64_t n = s->numel();
      const auto* p = reinterpret_cast<const uint8_t*>(&n);
      out.insert(out.end(), p, p + 8);
      out.insert(out.end(), s->data.begin(), s->data.end());
    }
    return out;
  }

  std::vector<uint8_t> zip_file(const std::vector<uint8_t>& pickle, const TempDir& tmp) {
    const std::string f = opt_.zip_folder.empty() ? "" : opt_.zip_folder + "/";
    std::vector<std::pair<std::string, std::vector<uint8_t>>> entries;
    entries.push_back({f + "data.pkl", pickle});
    entries.push_back({f + "byteorder", {'l', 'i', 't', 't', 'l', 'e'}});
    for (const auto& s : storages_) entries.push_back({f + "data/" + s.key, s.data});
    entries.push_back({f + "version", {'3', '\n'}});
    return zip_bytes(entries, tmp);
  }

 public:
  // A zip archive with these entries, stored (uncompressed) as torch.save writes them.
  static std::vector<uint8_t> zip_bytes(const std::vector<std::pair<std::string, std::vector<uint8_t>>>& entries,
                                        const TempDir& tmp) {
    const std::string path = tmp / ("archive" + std::to_string(counter_++) + ".pt");
    int err = 0;
    zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!z) throw Error("test: cannot create " + path);
    for (const auto& [name, data] : entries) {
      zip_source_t* src = zip_source_buffer(z, data.data(), data.size(), 0);
      const zip_int64_t idx = src ? zip_file_add(z, name.c_str(), src, ZIP_FL_OVERWRITE) : -1;
      if (idx < 0) throw Error("test: cannot add " + name);
      zip_set_file_compression(z, zip_uint64_t(idx), ZIP_CM_STORE, 0);  // torch stores, never deflates
    }
    if (zip_close(z) != 0) throw Error("test: cannot write " + path);
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

 private:
  const std::map<std::string, Tensor>& tensors_;
  SaveOptions opt_;
  std::vector<Storage> storages_;
  std::map<std::string, TensorPlan> plans_;
  static inline int counter_ = 0;
};

// Deterministic weights of the right shapes for any architecture (distinct values, exact in float32).
inline ModelWeights synthetic_weights(const Architecture& arch, uint32_t seed = 1) {
  ModelWeights w;
  w.arch = arch;
  uint32_t state = seed * 2654435761u + 1;
  for (const auto& [key, shape] : expected_tensor_shapes(arch)) {
    Tensor t(shape);
    for (float& v : t.data) {
      state = state * 1664525u + 1013904223u;
      v = float(int32_t(state >> 8) - (1 << 23)) / float(1 << 23);
      if (key.ends_with("running_var")) v = std::abs(v) + 0.5f;
    }
    w.tensors[key] = std::move(t);
  }
  return w;
}

inline std::vector<uint8_t> save_checkpoint(const ModelWeights& w, const SaveOptions& opt, const TempDir& tmp) {
  return TorchSaver(w.tensors, opt).save(tmp);
}

}  // namespace grconv::testing
