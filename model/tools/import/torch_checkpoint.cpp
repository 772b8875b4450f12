#include "model/tools/import/torch_checkpoint.hpp"

#include <zip.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>

#include "model/base/error.hpp"
#include "model/base/tensor_limits.hpp"

namespace grconv {
namespace {

using pickle::GlobalKind;
using pickle::Graph;
using pickle::Kind;
using pickle::kNoValue;
using pickle::Value;
using pickle::ValueId;

// Exactly what GR-ConvNet checkpoints reference (../shared/models/grconvnet3_cornell_rgbd_ch16/README.md),
// plus set, which torch >= 1.6 full-module pickles use for _non_persistent_buffers_set.
constexpr pickle::AllowedGlobal kAllowlist[] = {
    {"collections", "OrderedDict", GlobalKind::dict_type},
    {"builtins", "set", GlobalKind::set_type},
    {"torch._utils", "_rebuild_tensor_v2", GlobalKind::function},
    {"torch._utils", "_rebuild_parameter", GlobalKind::function},
    {"torch", "FloatStorage", GlobalKind::tag},
    {"torch", "LongStorage", GlobalKind::tag},
    {"inference.models.grconvnet3", "GenerativeResnet", GlobalKind::klass},
    {"inference.models.grconvnet3", "ResidualBlock", GlobalKind::klass},
    {"inference.models.grasp_model", "ResidualBlock", GlobalKind::klass},
    {"torch.nn.modules.conv", "Conv2d", GlobalKind::klass},
    {"torch.nn.modules.conv", "ConvTranspose2d", GlobalKind::klass},
    {"torch.nn.modules.batchnorm", "BatchNorm2d", GlobalKind::klass},
    {"torch.nn.modules.dropout", "Dropout", GlobalKind::klass},
};

// LONG1 payload of torch's legacy MAGIC_NUMBER 0x1950a86a20f9469cfc6c, little-endian.
constexpr uint8_t kLegacyMagic[10] = {0x6c, 0xfc, 0x9c, 0x46, 0xf9, 0x20, 0x6a, 0xa8, 0x50, 0x19};
constexpr int64_t kLegacyProtocolVersion = 1001;
// Per storage and tensor: what the largest tensor of a supported GR-ConvNet3 can need (model/core/tensor.hpp).
constexpr uint64_t kMaxElements = uint64_t(kMaxTensorElements);
constexpr size_t kMaxEntries = 100000;  // state_dict entries
constexpr size_t kMaxModules = 10000;
constexpr int kMaxModuleDepth = 32;
constexpr uint64_t kMaxPickleBytes = uint64_t(1) << 30;

enum class Element { f32, i64 };

struct StorageInfo {
  Element element = Element::f32;
  size_t element_size = 4;
  uint64_t numel = 0;
};

// One persistent id: which storage, and (legacy views) which slice of it the tensor sees.
struct StorageRef {
  std::string key;
  StorageInfo info;
  uint64_t view_offset = 0;
  uint64_t view_numel = 0;
};

struct TensorRef {
  StorageRef storage;
  int64_t offset = 0;
  Shape size;
  std::vector<int64_t> stride;
};

const char* const kWrapperKeys[] = {"state_dict", "model_state_dict", "model", "net"};

class Reader {
 public:
  Reader(const Graph& graph, const std::string& what, bool legacy) : g_(graph), what_(what), legacy_(legacy) {}

  [[noreturn]] void fail(const std::string& message) const { throw Error(what_ + ": " + message); }

  const Value& at(ValueId id) const { return g_.at(id); }

  int64_t as_int(ValueId id, const std::string& field) const {
    const Value& v = at(id);
    if (v.kind != Kind::integer) fail(field + " is a " + pickle::kind_name(v.kind) + ", expected an int");
    return v.integer;
  }
  const std::string& as_string(ValueId id, const std::string& field) const {
    const Value& v = at(id);
    if (v.kind != Kind::string) fail(field + " is a " + pickle::kind_name(v.kind) + ", expected a str");
    return v.text;
  }
  const std::vector<ValueId>& as_tuple(ValueId id, const std::string& field) const {
    const Value& v = at(id);
    if (v.kind != Kind::tuple) fail(field + " is a " + pickle::kind_name(v.kind) + ", expected a tuple");
    return v.items;
  }

  // ('storage', FloatStorage|LongStorage, key, location, numel[, view_metadata (legacy only)])
  StorageRef storage_ref(ValueId pid) const {
    const Value& t = at(pid);
    if (t.kind != Kind::tuple || t.items.empty()) fail("persistent id is not a tuple");
    const std::string& type = as_string(t.items[0], "persistent id type");
    if (type != "storage") fail("unsupported persistent id type '" + type + "'");
    if (t.items.size() != (legacy_ ? 6u : 5u))
      fail("storage persistent id has " + std::to_string(t.items.size()) + " fields, expected " +
           (legacy_ ? "6" : "5"));
    StorageRef ref;
    const Value& tag = at(t.items[1]);
    if (tag.kind != Kind::global) fail("storage type is not a torch storage class");
    if (tag.text == "torch.FloatStorage") ref.info = {Element::f32, 4, 0};
    else if (tag.text == "torch.LongStorage") ref.info = {Element::i64, 8, 0};
    else fail("unsupported storage type '" + tag.text + "' (only float32 weights are imported)");
    ref.key = as_string(t.items[2], "storage key");
    const int64_t numel = as_int(t.items[4], "storage '" + ref.key + "' size");
    if (numel < 0 || uint64_t(numel) > kMaxElements)
      fail("storage '" + ref.key + "' has " + std::to_string(numel) + " elements, more than the " +
           std::to_string(kMaxElements) + " of the largest tensor a supported GR-ConvNet3 has");
    ref.info.numel = uint64_t(numel);
    ref.view_numel = ref.info.numel;
    if (legacy_ && at(t.items[5]).kind != Kind::none) {
      const auto& view = as_tuple(t.items[5], "storage view metadata");
      if (view.size() != 3) fail("storage view metadata of '" + ref.key + "' is not (key, offset, size)");
      const int64_t off = as_int(view[1], "view offset"), len = as_int(view[2], "view size");
      if (off < 0 || len < 0 || uint64_t(off) > ref.info.numel || uint64_t(len) > ref.info.numel - uint64_t(off))
        fail("view [" + std::to_string(off) + ", +" + std::to_string(len) + ") lies outside storage '" + ref.key +
             "' of " + std::to_string(ref.info.numel) + " elements");
      ref.view_offset = uint64_t(off);
      ref.view_numel = uint64_t(len);
    }
    return ref;
  }

  // Every storage the pickle references, by key (element type and size must agree between references).
  std::map<std::string, StorageInfo> referenced_storages() const {
    std::map<std::string, StorageInfo> out;
    for (const Value& v : g_.values) {
      if (v.kind != Kind::persistent) continue;
      const StorageRef ref = storage_ref(v.items.at(0));
      auto [it, fresh] = out.emplace(ref.key, ref.info);
      if (!fresh && (it->second.element != ref.info.element || it->second.numel != ref.info.numel))
        fail("storage '" + ref.key + "' is referenced with two different types or sizes");
    }
    return out;
  }

  void set_storage_bytes(std::map<std::string, std::span<const uint8_t>> bytes) {
    storage_bytes_ = std::move(bytes);
    for (const auto& [key, b] : storage_bytes_) total_storage_elements_ += b.size() / 4;
  }

  TorchCheckpoint read_root() {
    ValueId root = g_.root;
    const Value* v = &at(root);
    if (v->kind == Kind::dict && !has_tensor_values(root)) {
      for (const char* key : kWrapperKeys) {
        const ValueId inner = g_.dict_get(root, key);
        if (inner != kNoValue && (at(inner).kind == Kind::dict || at(inner).kind == Kind::object)) {
          out_.details["wrapper_key"] = key;
          root = inner;
          v = &at(root);
          break;
        }
      }
    }
    if (v->kind == Kind::object) {
      out_.content = "module " + at(v->items.at(0)).text;
      walk_module(root, "", 0);
    } else if (v->kind == Kind::dict) {
      out_.content = "state_dict";
      for (size_t i = 0; i + 1 < v->items.size(); i += 2)
        add_entry(as_string(v->items[i], "state_dict key"), v->items[i + 1]);
    } else {
      fail(std::string("checkpoint holds a ") + pickle::kind_name(v->kind) + ", not a module or a state_dict");
    }
    strip_data_parallel_prefix();
    return std::move(out_);
  }

 private:
  bool is_tensor(ValueId id) const {
    const Value& v = at(id);
    if (v.kind != Kind::call) return false;
    const std::string& f = at(v.items.at(0)).text;
    return f == "torch._utils._rebuild_tensor_v2" || f == "torch._utils._rebuild_parameter";
  }
  bool has_tensor_values(ValueId dict) const {
    const Value& d = at(dict);
    for (size_t i = 1; i < d.items.size(); i += 2)
      if (is_tensor(d.items[i])) return true;
    return false;
  }

  TensorRef tensor_ref(ValueId id, const std::string& key, int depth = 0) const {
    const Value& v = at(id);
    if (v.kind != Kind::call || depth > 1)
      fail("entry '" + key + "' is a " + pickle::kind_name(v.kind) + ", not a tensor");
    const std::string& f = at(v.items.at(0)).text;
    const auto& args = as_tuple(v.items.at(1), "arguments of " + f);
    if (f == "torch._utils._rebuild_parameter") {
      if (args.size() < 1 || args.size() > 3)
        fail("'" + key + "': _rebuild_parameter takes (tensor, requires_grad, hooks)");
      return tensor_ref(args[0], key, depth + 1);
    }
    if (f != "torch._utils._rebuild_tensor_v2") fail("entry '" + key + "' is built by " + f + ", not a tensor");
    if (args.size() != 6 && args.size() != 7)
      fail("'" + key + "': _rebuild_tensor_v2 has " + std::to_string(args.size()) + " arguments, expected 6 or 7");
    const Value& storage = at(args[0]);
    if (storage.kind != Kind::persistent) fail("'" + key + "': tensor storage is not a persistent storage reference");
    TensorRef t;
    t.storage = storage_ref(storage.items.at(0));
    t.offset = as_int(args[1], "'" + key + "' storage offset");
    for (ValueId d : as_tuple(args[2], "'" + key + "' size")) t.size.push_back(as_int(d, "'" + key + "' size"));
    for (ValueId s : as_tuple(args[3], "'" + key + "' stride")) t.stride.push_back(as_int(s, "'" + key + "' stride"));
    return t;
  }

  // A contiguous float32 copy of the (possibly strided, offset) tensor; every index is checked.
  Tensor materialize(const TensorRef& t, const std::string& key) {
    if (t.size.size() != t.stride.size()) fail("'" + key + "': size and stride have different ranks");
    if (t.size.size() > 8) fail("'" + key + "': rank " + std::to_string(t.size.size()) + " is not supported");
    if (t.offset < 0) fail("'" + key + "': negative storage offset");
    uint64_t numel = 1, last = uint64_t(t.offset);
    for (size_t d = 0; d < t.size.size(); ++d) {
      if (t.size[d] < 0 || uint64_t(t.size[d]) > kMaxElements || t.stride[d] < 0 ||
          uint64_t(t.stride[d]) > kMaxElements)
        fail("'" + key + "': bad size/stride " + std::to_string(t.size[d]) + "/" + std::to_string(t.stride[d]));
      numel *= uint64_t(t.size[d]);
      if (numel > kMaxElements) fail("'" + key + "': too many elements");
      if (t.size[d] > 0) last += uint64_t(t.size[d] - 1) * uint64_t(t.stride[d]);
    }
    if (numel > t.storage.view_numel)  // also bounds the allocation below by the data actually in the file
      fail("'" + key + "' has more elements than its storage (broadcast views are not supported)");
    materialized_ += numel;
    if (materialized_ > 4 * total_storage_elements_ + (uint64_t(1) << 20))
      fail("tensors reference the same storage data over and over (" + std::to_string(materialized_) + " elements)");
    Tensor out(Shape(t.size.begin(), t.size.end()));
    if (numel == 0) return out;
    if (last >= t.storage.view_numel)
      fail("'" + key + "': element " + std::to_string(last) + " lies outside its storage '" + t.storage.key + "' of " +
           std::to_string(t.storage.view_numel) + " elements");
    auto it = storage_bytes_.find(t.storage.key);
    if (it == storage_bytes_.end()) fail("'" + key + "': storage '" + t.storage.key + "' has no data");
    const std::span<const uint8_t> bytes = it->second;
    if (bytes.size() < (t.storage.view_offset + t.storage.view_numel) * 4)
      fail("'" + key + "': storage '" + t.storage.key + "' is shorter than its view");
    const uint8_t* base = bytes.data() + t.storage.view_offset * 4;
    std::vector<int64_t> index(t.size.size(), 0);
    for (uint64_t i = 0; i < numel; ++i) {
      uint64_t element = uint64_t(t.offset);
      for (size_t d = 0; d < index.size(); ++d) element += uint64_t(index[d]) * uint64_t(t.stride[d]);
      std::memcpy(&out.data[i], base + element * 4, 4);
      for (size_t d = index.size(); d-- > 0;) {  // next C-order index
        if (++index[d] < t.size[d]) break;
        index[d] = 0;
      }
    }
    return out;
  }

  void add_entry(const std::string& key, ValueId value) {
    if (key.empty() || key.size() > 255) fail("state_dict key of length " + std::to_string(key.size()));
    if (at(value).kind == Kind::none) return;  // e.g. a Conv2d without bias
    if (out_.tensors.size() + out_.skipped.size() >= kMaxEntries)
      fail("more than " + std::to_string(kMaxEntries) + " tensors");
    const TensorRef t = tensor_ref(value, key);
    if (t.storage.info.element == Element::i64) {
      if (!key.ends_with("num_batches_tracked"))
        fail("'" + key + "' is an int64 tensor (LongStorage); only float32 weights are imported");
      out_.skipped.push_back(key);  // a training counter, not a weight
      return;
    }
    out_.tensors[key] = materialize(t, key);
  }

  void add_entries(ValueId dict, const std::string& prefix, const std::vector<std::string>& excluded,
                   const char* field) {
    if (dict == kNoValue) return;
    const Value& d = at(dict);
    if (d.kind != Kind::dict) fail("module '" + prefix + "' " + field + " is a " + pickle::kind_name(d.kind));
    for (size_t i = 0; i + 1 < d.items.size(); i += 2) {
      const std::string& name = as_string(d.items[i], std::string(field) + " key");
      bool skip = false;
      for (const auto& e : excluded) skip = skip || e == name;
      if (!skip) add_entry(prefix + name, d.items[i + 1]);
    }
  }

  void walk_module(ValueId id, const std::string& prefix, int depth) {
    if (depth > kMaxModuleDepth) fail("modules nested deeper than " + std::to_string(kMaxModuleDepth));
    if (++modules_visited_ > kMaxModules) fail("more than " + std::to_string(kMaxModules) + " modules");
    const std::string where = prefix.empty() ? "the root module"
                                             : "module '" + prefix.substr(0, prefix.size() - 1) + "'";
    const Value& m = at(id);
    if (m.kind != Kind::object) fail(where + " is a " + pickle::kind_name(m.kind) + ", not an nn.Module");
    if (m.state == kNoValue || at(m.state).kind != Kind::dict) fail(where + " has no attribute dict");
    const ValueId state = m.state;
    const ValueId params = g_.dict_get(state, "_parameters"), buffers = g_.dict_get(state, "_buffers"),
                  modules = g_.dict_get(state, "_modules");
    if (params == kNoValue && buffers == kNoValue && modules == kNoValue)
      fail(where + " (" + at(m.items.at(0)).text + ") has no _parameters, _buffers or _modules");
    std::vector<std::string> non_persistent;  // buffers a state_dict leaves out (torch >= 1.6)
    if (const ValueId np = g_.dict_get(state, "_non_persistent_buffers_set"); np != kNoValue) {
      const Value& s = at(np);
      if (s.kind != Kind::set) fail(where + " _non_persistent_buffers_set is not a set");
      for (ValueId name : s.items) non_persistent.push_back(as_string(name, "non-persistent buffer name"));
    }
    add_entries(params, prefix, {}, "_parameters");
    add_entries(buffers, prefix, non_persistent, "_buffers");
    if (modules == kNoValue) return;
    const Value& children = at(modules);
    if (children.kind != Kind::dict) fail(where + " _modules is a " + pickle::kind_name(children.kind));
    for (size_t i = 0; i + 1 < children.items.size(); i += 2) {
      const std::string& name = as_string(children.items[i], "_modules key");
      if (at(children.items[i + 1]).kind == Kind::none) continue;
      walk_module(children.items[i + 1], prefix + name + ".", depth + 1);
    }
  }

  // nn.DataParallel saves every key as "module.<key>".
  void strip_data_parallel_prefix() {
    if (out_.tensors.empty()) return;
    for (const auto& [key, t] : out_.tensors)
      if (!key.starts_with("module.")) return;
    std::map<std::string, Tensor> stripped;
    for (auto& [key, t] : out_.tensors) stripped[key.substr(7)] = std::move(t);
    out_.tensors = std::move(stripped);
    out_.details["stripped_prefix"] = "module.";
  }

  const Graph& g_;
  const std::string& what_;
  bool legacy_;
  std::map<std::string, std::span<const uint8_t>> storage_bytes_;
  size_t modules_visited_ = 0;
  uint64_t total_storage_elements_ = 0, materialized_ = 0;
  TorchCheckpoint out_;
};

// ---- legacy container ---------------------------------------------------------------------------------

// Legacy pickles name each nn.Module class through a ('module', class, source_file, source) persistent id.
ValueId load_legacy_persistent(const Graph& g, ValueId pid) {
  const Value& t = g.at(pid);
  if (t.kind != Kind::tuple || t.items.size() != 4) return kNoValue;
  const Value& type = g.at(t.items[0]);
  if (type.kind != Kind::string || type.text != "module") return kNoValue;
  const Value& cls = g.at(t.items[1]);
  if (cls.kind != Kind::global || cls.global_kind != GlobalKind::klass)
    throw Error("module persistent id does not name an allowlisted nn.Module class");
  return t.items[1];
}

TorchCheckpoint parse_legacy(std::span<const uint8_t> bytes, const std::string& what) {
  const auto allow = torch_checkpoint_allowlist();
  size_t pos = 0;
  const Graph magic = pickle::unpickle(bytes, pos, allow, what + " (magic number)");
  const Value& m = magic.at(magic.root);
  if (m.kind != Kind::big_integer || m.text.size() != sizeof kLegacyMagic ||
      std::memcmp(m.text.data(), kLegacyMagic, sizeof kLegacyMagic) != 0)
    throw Error(what + ": not a PyTorch checkpoint (legacy magic number missing)");
  const Graph protocol = pickle::unpickle(bytes, pos, allow, what + " (protocol version)");
  const Value& p = protocol.at(protocol.root);
  if (p.kind != Kind::integer || p.integer != kLegacyProtocolVersion)
    throw Error(what + ": unsupported legacy torch.save protocol version" +
                (p.kind == Kind::integer ? " " + std::to_string(p.integer) : std::string()) + " (expected 1001)");
  const Graph sys_info = pickle::unpickle(bytes, pos, allow, what + " (sys_info)");
  if (sys_info.at(sys_info.root).kind != Kind::dict) throw Error(what + ": sys_info is not a dict");
  if (const ValueId le = sys_info.dict_get(sys_info.root, "little_endian"); le != kNoValue) {
    const Value& v = sys_info.at(le);
    if (v.kind != Kind::boolean || !v.boolean) throw Error(what + ": big-endian checkpoints are not supported");
  }
  const Graph object = pickle::unpickle(bytes, pos, allow, what, load_legacy_persistent);
  const Graph keys = pickle::unpickle(bytes, pos, allow, what + " (storage keys)");
  const Value& key_list = keys.at(keys.root);
  if (key_list.kind != Kind::list) throw Error(what + ": storage key list is not a list");

  Reader reader(object, what, true);
  const auto referenced = reader.referenced_storages();
  std::map<std::string, std::span<const uint8_t>> storage_bytes;
  for (ValueId k : key_list.items) {
    const Value& kv = keys.at(k);
    if (kv.kind != Kind::string) throw Error(what + ": storage key is not a str");
    auto it = referenced.find(kv.text);
    if (it == referenced.end())
      throw Error(what + ": storage '" + kv.text + "' is in the data section but never referenced");
    if (storage_bytes.count(kv.text)) throw Error(what + ": storage '" + kv.text + "' is listed twice");
    if (bytes.size() - pos < 8) throw Error(what + ": truncated at storage '" + kv.text + "' (no element count)");
    uint64_t numel;
    std::memcpy(&numel, bytes.data() + pos, 8);
    pos += 8;
    if (numel != it->second.numel)
      throw Error(what + ": storage '" + kv.text + "' holds " + std::to_string(numel) + " elements, the pickle says " +
                  std::to_string(it->second.numel));
    const uint64_t nbytes = numel * it->second.element_size;
    if (bytes.size() - pos < nbytes)
      throw Error(what + ": truncated in storage '" + kv.text + "' (" + std::to_string(bytes.size() - pos) + " of " +
                  std::to_string(nbytes) + " bytes)");
    storage_bytes[kv.text] = bytes.subspan(pos, size_t(nbytes));
    pos += size_t(nbytes);
  }
  for (const auto& [key, info] : referenced)
    if (!storage_bytes.count(key)) throw Error(what + ": storage '" + key + "' is referenced but has no data");
  if (pos != bytes.size())
    throw Error(what + ": " + std::to_string(bytes.size() - pos) + " unexpected bytes after the last storage");

  reader.set_storage_bytes(std::move(storage_bytes));
  TorchCheckpoint out = reader.read_root();
  out.container = "pytorch-legacy";
  out.details["torch_protocol_version"] = kLegacyProtocolVersion;
  return out;
}

// ---- zip container ------------------------------------------------------------------------------------

class ZipReader {
 public:
  ZipReader(std::span<const uint8_t> bytes, const std::string& what) : what_(what) {
    zip_error_t error;
    zip_error_init(&error);
    zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
    if (!source) fail_zip("cannot read the zip archive", &error);
    archive_ = zip_open_from_source(source, ZIP_RDONLY, &error);
    if (!archive_) {
      zip_source_free(source);
      fail_zip("not a readable zip archive (truncated or corrupt?)", &error);
    }
  }
  ~ZipReader() {
    if (archive_) zip_discard(archive_);  // read-only: nothing to write back
  }
  ZipReader(const ZipReader&) = delete;
  ZipReader& operator=(const ZipReader&) = delete;

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    const zip_int64_t n = zip_get_num_entries(archive_, 0);
    for (zip_int64_t i = 0; i < n; ++i)
      if (const char* name = zip_get_name(archive_, zip_uint64_t(i), 0)) out.emplace_back(name);
    return out;
  }
  bool has(const std::string& name) const { return zip_name_locate(archive_, name.c_str(), 0) >= 0; }

  std::vector<uint8_t> read(const std::string& name, uint64_t max_size) const {
    const zip_int64_t index = zip_name_locate(archive_, name.c_str(), 0);
    if (index < 0) throw Error(what_ + ": archive has no entry '" + name + "'");
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive_, zip_uint64_t(index), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE))
      throw Error(what_ + ": cannot stat entry '" + name + "'");
    if (st.size > max_size)
      throw Error(what_ + ": entry '" + name + "' inflates to " + std::to_string(st.size) + " bytes, more than the " +
                  std::to_string(max_size) + " it may hold");
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> file(zip_fopen_index(archive_, zip_uint64_t(index), 0),
                                                            &zip_fclose);
    if (!file) throw Error(what_ + ": cannot open entry '" + name + "': " + zip_strerror(archive_));
    // Chunked, so that a corrupt size field costs only the memory of the data really there.
    std::vector<uint8_t> out;
    constexpr size_t kChunk = size_t(1) << 20;
    while (out.size() < st.size) {
      const size_t want = size_t(std::min<uint64_t>(kChunk, st.size - out.size()));
      const size_t at = out.size();
      out.resize(at + want);
      const zip_int64_t got = zip_fread(file.get(), out.data() + at, want);
      if (got != zip_int64_t(want)) throw Error(what_ + ": entry '" + name + "' is truncated or corrupt");
    }
    uint8_t extra;  // reading to the end makes libzip check the CRC
    if (zip_fread(file.get(), &extra, 1) != 0) throw Error(what_ + ": entry '" + name + "' is corrupt (CRC or size)");
    return out;
  }

 private:
  [[noreturn]] void fail_zip(const std::string& message, zip_error_t* error) const {
    const std::string detail = zip_error_strerror(error);
    zip_error_fini(error);
    throw Error(what_ + ": " + message + ": " + detail);
  }

  zip_t* archive_ = nullptr;
  const std::string& what_;
};

std::string trimmed(const std::vector<uint8_t>& bytes) {
  std::string s(bytes.begin(), bytes.end());
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

TorchCheckpoint parse_zip(std::span<const uint8_t> bytes, const std::string& what) {
  ZipReader zip(bytes, what);
  std::string folder;
  int found = 0;
  for (const auto& name : zip.names()) {
    const size_t slash = name.find('/');
    if (name == "data.pkl" || (slash != std::string::npos && name.substr(slash) == "/data.pkl")) {
      folder = name.substr(0, name.size() - 8);
      ++found;
    }
  }
  if (found == 0) throw Error(what + ": zip archive has no <folder>/data.pkl: not a torch.save checkpoint");
  if (found > 1) throw Error(what + ": zip archive has several data.pkl entries");

  nlohmann::json details = {{"archive_folder", folder.empty() ? "" : folder.substr(0, folder.size() - 1)}};
  for (const std::string& version_entry : {folder + "version", folder + ".data/version"}) {
    if (!zip.has(version_entry)) continue;
    const std::string text = trimmed(zip.read(version_entry, 64));
    if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
      throw Error(what + ": archive version '" + text.substr(0, 16) + "' is not a number");
    details["archive_version"] = std::stoi(text);
    break;
  }
  if (zip.has(folder + "byteorder")) {
    const std::string order = trimmed(zip.read(folder + "byteorder", 64));
    if (order != "little")
      throw Error(what + ": byte order '" + order.substr(0, 16) + "' is not supported (little only)");
  }

  const std::vector<uint8_t> pkl = zip.read(folder + "data.pkl", kMaxPickleBytes);
  size_t pos = 0;
  const Graph object = pickle::unpickle(pkl, pos, torch_checkpoint_allowlist(), what + ":" + folder + "data.pkl");
  Reader reader(object, what, false);
  std::map<std::string, std::vector<uint8_t>> storage_data;  // owns the bytes the spans below point into
  for (const auto& [key, info] : reader.referenced_storages()) {
    const std::string entry = folder + "data/" + key;
    if (!zip.has(entry)) throw Error(what + ": storage '" + key + "' (" + entry + ") is missing from the archive");
    const uint64_t expected = info.numel * info.element_size;
    auto data = zip.read(entry, expected);
    if (data.size() != expected)
      throw Error(what + ": storage '" + key + "' has " + std::to_string(data.size()) + " bytes, expected " +
                  std::to_string(expected));
    storage_data[key] = std::move(data);
  }
  std::map<std::string, std::span<const uint8_t>> storage_bytes;
  for (const auto& [key, data] : storage_data) storage_bytes[key] = data;
  reader.set_storage_bytes(std::move(storage_bytes));
  TorchCheckpoint out = reader.read_root();
  out.container = "pytorch-zip";
  out.details.update(details);
  return out;
}

}  // namespace

std::span<const pickle::AllowedGlobal> torch_checkpoint_allowlist() { return kAllowlist; }

TorchCheckpoint parse_torch_checkpoint(std::span<const uint8_t> bytes, const std::string& what) {
  static const uint8_t kZip[4] = {'P', 'K', 3, 4};
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), kZip, 4) == 0) return parse_zip(bytes, what);
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "GRCVMODL", 8) == 0)
    throw Error(what + ": already a grconv model file, not a PyTorch checkpoint");
  if (bytes.size() > 262 && std::memcmp(bytes.data() + 257, "ustar", 5) == 0)
    throw Error(what + ": tar-format checkpoints (torch < 0.4) are not supported");
  if (bytes.size() >= 2 && bytes[0] == 0x80) return parse_legacy(bytes, what);
  throw Error(what + ": not a PyTorch checkpoint (neither a torch.save zip archive nor a legacy pickle)");
}

TorchCheckpoint read_torch_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open checkpoint '" + path + "'");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_torch_checkpoint(bytes, path);
}

}  // namespace grconv
