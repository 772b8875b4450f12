#pragma once
// A restricted Python unpickler (protocols 0-5 opcodes that torch.save emits, binary forms only).
// It never executes anything: GLOBAL / STACK_GLOBAL resolve only names on a caller-given allowlist, and
// REDUCE / NEWOBJ / BUILD / BINPERSID record what would have been called as plain graph nodes for the
// caller to interpret. Values live in one arena and refer to each other by index, so cycles and deep
// nesting cannot blow the stack or leak. Every read is bounds-checked; bad input throws grconv::Error.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace grconv::pickle {

using ValueId = uint32_t;
inline constexpr ValueId kNoValue = 0xffffffffu;

enum class Kind : uint8_t {
  none,
  boolean,
  integer,      // fits int64
  big_integer,  // LONG1/LONG4 wider than 64 bits: `text` holds the little-endian two's-complement bytes
  floating,
  string,      // text: UTF-8 as stored
  bytes,       // text: raw bytes (BINSTRING / BINBYTES)
  tuple,       // items
  list,        // items
  dict,        // items: key0, value0, key1, value1, ... (later duplicates win on lookup)
  set,         // items
  global,      // text: "module.name"; global_kind says what it may do
  object,      // an instance of an allowed class: items = {class, args}; state = BUILD argument
  call,        // an allowed function applied: items = {function, args tuple}
  persistent,  // BINPERSID: items = {persistent id}
};

const char* kind_name(Kind kind);

// What an allowlisted global may be used for.
enum class GlobalKind : uint8_t {
  dict_type,  // collections.OrderedDict: calling it yields a dict
  set_type,   // builtins.set: calling it with a list yields a set
  klass,      // NEWOBJ / REDUCE make an `object`, BUILD sets its state
  function,   // REDUCE makes a `call` node
  tag,        // a value only (e.g. torch.FloatStorage inside a persistent id); never called
};

struct AllowedGlobal {
  std::string_view module, name;
  GlobalKind kind;
};

struct Value {
  Kind kind = Kind::none;
  GlobalKind global_kind = GlobalKind::tag;
  bool boolean = false;
  int64_t integer = 0;
  double floating = 0.0;
  std::string text;
  std::vector<ValueId> items;
  ValueId state = kNoValue;
};

// The result of one pickle: every value it created, and the one STOP returned.
struct Graph {
  std::vector<Value> values;
  ValueId root = kNoValue;

  const Value& at(ValueId id) const;
  // dict lookup by string key (the last matching entry wins, as in Python); kNoValue if absent.
  ValueId dict_get(ValueId dict, std::string_view key) const;
};

struct Limits {
  // A GR-ConvNet module pickle has ~10k values whatever its channel count; these bound memory on hostile input.
  size_t max_values = size_t(1) << 20;  // graph nodes
  size_t max_memo = size_t(1) << 20;    // distinct memo slots
  // Container item slots written in all, counting every copy (set(L), OrderedDict(d), APPENDS, ...): bounds
  // both the graph's memory (4 bytes a slot) and the work, which a few bytes that copy a large memoised list
  // again and again would otherwise make quadratic (1 MB of pickle asking for ~100 GB). A GR-ConvNet
  // state_dict pickle writes ~30k.
  size_t max_items = size_t(1) << 24;
};

// Called at BINPERSID with the persistent id; returns the value to push, or kNoValue to push a
// `persistent` node for the caller to resolve later.
using PersistentLoad = std::function<ValueId(const Graph&, ValueId pid)>;

// Unpickles the pickle starting at bytes[pos]; on return pos is just past its STOP.
// `what` names the source in error messages. Globals not on `allowed` are refused by name.
Graph unpickle(std::span<const uint8_t> bytes, size_t& pos, std::span<const AllowedGlobal> allowed,
               const std::string& what, const PersistentLoad& persistent_load = {}, const Limits& limits = {});

}  // namespace grconv::pickle
