#include "model/tools/import/pickle.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <unordered_map>

#include "model/base/error.hpp"

namespace grconv::pickle {
namespace {

// Opcodes (CPython Lib/pickle.py names).
enum Op : uint8_t {
  MARK = '(',
  STOP = '.',
  POP = '0',
  POP_MARK = '1',
  DUP = '2',
  BININT = 'J',
  BININT1 = 'K',
  BININT2 = 'M',
  NONE = 'N',
  BINPERSID = 'Q',
  REDUCE = 'R',
  BINSTRING = 'T',
  SHORT_BINSTRING = 'U',
  BINUNICODE = 'X',
  APPEND = 'a',
  BUILD = 'b',
  GLOBAL = 'c',
  DICT = 'd',
  EMPTY_DICT = '}',
  APPENDS = 'e',
  BINGET = 'h',
  LONG_BINGET = 'j',
  LIST = 'l',
  EMPTY_LIST = ']',
  BINPUT = 'q',
  LONG_BINPUT = 'r',
  SETITEM = 's',
  TUPLE = 't',
  EMPTY_TUPLE = ')',
  SETITEMS = 'u',
  BINFLOAT = 'G',
  BINBYTES = 'B',
  SHORT_BINBYTES = 'C',
  PROTO = 0x80,
  NEWOBJ = 0x81,
  TUPLE1 = 0x85,
  TUPLE2 = 0x86,
  TUPLE3 = 0x87,
  NEWTRUE = 0x88,
  NEWFALSE = 0x89,
  LONG1 = 0x8a,
  LONG4 = 0x8b,
  SHORT_BINUNICODE = 0x8c,
  BINUNICODE8 = 0x8d,
  BINBYTES8 = 0x8e,
  EMPTY_SET = 0x8f,
  ADDITEMS = 0x90,
  FROZENSET = 0x91,
  NEWOBJ_EX = 0x92,
  STACK_GLOBAL = 0x93,
  MEMOIZE = 0x94,
  FRAME = 0x95,
};

// Opcodes we deliberately do not implement, named for the error message.
const char* refused_opcode_name(uint8_t op) {
  switch (op) {
    case 'i': return "INST (calls a class by name)";
    case 'o': return "OBJ (calls a class)";
    case 'P': return "PERSID (text persistent id)";
    case 0x82:
    case 0x83:
    case 0x84: return "EXT1/EXT2/EXT4 (copyreg extension registry)";
    case 'I':
    case 'L':
    case 'F':
    case 'S':
    case 'V': return "protocol-0 text literal";
    case 'g':
    case 'p': return "protocol-0 text memo (GET/PUT)";
    case 0x96:
    case 0x97:
    case 0x98: return "protocol-5 out-of-band buffer";
    default: return nullptr;
  }
}

class Machine {
 public:
  Machine(std::span<const uint8_t> bytes, size_t pos, std::span<const AllowedGlobal> allowed, const std::string& what,
          const PersistentLoad& persistent_load, const Limits& limits)
      : bytes_(bytes), pos_(pos), allowed_(allowed), what_(what), persistent_load_(persistent_load), limits_(limits) {}

  Graph run(size_t& end) {
    if (pos_ >= bytes_.size()) fail("no pickle data (file ends here)");
    for (;;) {
      op_offset_ = pos_;
      const uint8_t op = u8();
      if (step(op)) break;
    }
    end = pos_;
    return std::move(graph_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(what_ + ": pickle offset " + std::to_string(op_offset_) + ": " + message);
  }

  // ---- reading -------------------------------------------------------------------------------------
  void need(uint64_t n) const {
    if (n > bytes_.size() - pos_) fail("truncated (needs " + std::to_string(n) + " more bytes)");
  }
  uint8_t u8() {
    need(1);
    return bytes_[pos_++];
  }
  template <typename T>
  T le() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;  // little-endian hosts only, as the rest of the project
  }
  std::string take(uint64_t n) {
    need(n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), size_t(n));
    pos_ += size_t(n);
    return s;
  }
  std::string line() {
    const size_t start = pos_;
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n') {
      if (pos_ - start > 256) fail("GLOBAL name longer than 256 bytes");
      ++pos_;
    }
    if (pos_ >= bytes_.size()) fail("truncated GLOBAL name");
    std::string s(reinterpret_cast<const char*>(bytes_.data() + start), pos_ - start);
    ++pos_;
    return s;
  }

  // ---- graph ---------------------------------------------------------------------------------------
  ValueId make(Value v) {
    if (graph_.values.size() >= limits_.max_values)
      fail("too many values (limit " + std::to_string(limits_.max_values) + ")");
    graph_.values.push_back(std::move(v));
    return ValueId(graph_.values.size() - 1);
  }
  ValueId make(Kind kind) {
    Value v;
    v.kind = kind;
    return make(std::move(v));
  }
  ValueId make_int(int64_t i) {
    Value v;
    v.kind = Kind::integer;
    v.integer = i;
    return make(std::move(v));
  }
  ValueId make_text(Kind kind, std::string s) {
    Value v;
    v.kind = kind;
    v.text = std::move(s);
    return make(std::move(v));
  }
  // Every container slot written is charged here first, before the memory is asked for.
  void charge(size_t items) {
    if (items > limits_.max_items - items_used_)
      fail("pickle exceeds its item budget (" + std::to_string(limits_.max_items) +
           " container items in all, copies included)");
    items_used_ += items;
  }
  ValueId make_seq(Kind kind, std::vector<ValueId> items) {
    charge(items.size());
    Value v;
    v.kind = kind;
    v.items = std::move(items);
    return make(std::move(v));
  }
  Value& val(ValueId id) { return graph_.values[id]; }
  const Value& val(ValueId id) const { return graph_.values[id]; }

  // ---- stack ---------------------------------------------------------------------------------------
  void push(ValueId id) { stack_.push_back(id); }
  size_t floor() const { return marks_.empty() ? 0 : marks_.back(); }
  ValueId pop() {
    if (stack_.size() <= floor()) fail("stack underflow");
    const ValueId id = stack_.back();
    stack_.pop_back();
    return id;
  }
  ValueId& top() {
    if (stack_.size() <= floor()) fail("stack underflow");
    return stack_.back();
  }
  std::vector<ValueId> pop_mark() {
    if (marks_.empty()) fail("no MARK on the stack");
    const size_t m = marks_.back();
    marks_.pop_back();
    std::vector<ValueId> items(stack_.begin() + long(m), stack_.end());
    stack_.resize(m);
    return items;
  }

  void memo_put(uint64_t index) {
    if (stack_.empty()) fail("memo store with an empty stack");
    if (!memo_.count(uint32_t(index)) && memo_.size() >= limits_.max_memo) fail("memo too large");
    if (index > 0xffffffffull) fail("memo index out of range");
    memo_[uint32_t(index)] = stack_.back();
  }
  void memo_get(uint64_t index) {
    auto it = memo_.find(uint32_t(index));
    if (index > 0xffffffffull || it == memo_.end()) fail("memo slot " + std::to_string(index) + " was never stored");
    push(it->second);
  }

  // ---- names ---------------------------------------------------------------------------------------
  void push_global(std::string module, const std::string& name) {
    if (module == "__builtin__") module = "builtins";  // Python 2 spelling used by protocol-2 pickles
    for (const auto& g : allowed_) {
      if (g.module == module && g.name == name) {
        Value v;
        v.kind = Kind::global;
        v.global_kind = g.kind;
        v.text = module + "." + name;
        push(make(std::move(v)));
        return;
      }
    }
    std::string shown = module + "." + name;
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
    fail("refused pickle global '" + shown +
         "': not on the GR-ConvNet checkpoint allowlist (loading it could run code; see docs/model-format.md)");
  }

  const Value& expect_global(ValueId id, const char* opname) const {
    const Value& v = val(id);
    if (v.kind != Kind::global)
      fail(std::string(opname) + " on a " + kind_name(v.kind) + ", not on an allowlisted global");
    return v;
  }

  // The constructor-like behaviours of the allowlisted types (no code runs; we only build the graph).
  ValueId construct(ValueId callable, ValueId args, bool newobj) {
    // Copies, not references: make() may grow the arena and move the values.
    const Value g = expect_global(callable, newobj ? "NEWOBJ" : "REDUCE");
    if (val(args).kind != Kind::tuple) fail("arguments of " + g.text + " are not a tuple");
    charge(val(args).items.size());  // the copy below: a large argument tuple reduced again and again is work
    const std::vector<ValueId> arg_items = val(args).items;
    // Copies of a source container (make_seq charges them; each is no larger than a container already within
    // the budget), as make() may move the values.
    auto items_of = [&](ValueId id) { return val(id).items; };
    switch (g.global_kind) {
      case GlobalKind::dict_type: {
        if (arg_items.empty()) return make(Kind::dict);
        if (arg_items.size() != 1) fail(g.text + " takes at most one argument");
        const Kind src = val(arg_items[0]).kind;
        if (src == Kind::dict) return make_seq(Kind::dict, items_of(arg_items[0]));
        if (src != Kind::list && src != Kind::tuple) fail(g.text + " argument is not a list of pairs");
        std::vector<ValueId> kv;
        for (ValueId pair : val(arg_items[0]).items) {
          const Value& p = val(pair);
          if ((p.kind != Kind::tuple && p.kind != Kind::list) || p.items.size() != 2)
            fail(g.text + " argument is not a list of pairs");
          kv.push_back(p.items[0]);
          kv.push_back(p.items[1]);
        }
        return make_seq(Kind::dict, std::move(kv));
      }
      case GlobalKind::set_type: {
        if (arg_items.empty()) return make(Kind::set);
        const Kind src = val(arg_items[0]).kind;
        if (arg_items.size() != 1 || (src != Kind::list && src != Kind::tuple && src != Kind::set))
          fail(g.text + " argument is not a sequence");
        return make_seq(Kind::set, items_of(arg_items[0]));
      }
      case GlobalKind::klass: return make_seq(Kind::object, {callable, args});
      case GlobalKind::function:
        if (newobj) fail("NEWOBJ on function " + g.text);
        return make_seq(Kind::call, {callable, args});
      case GlobalKind::tag: break;
    }
    fail(g.text + " is not callable in a checkpoint");
  }

  void append_to(ValueId target, const std::vector<ValueId>& items, const char* opname) {
    Value& t = val(target);
    if (t.kind != Kind::list && t.kind != Kind::set)
      fail(std::string(opname) + " on a " + kind_name(t.kind) + " (only lists are supported)");
    charge(items.size());
    t.items.insert(t.items.end(), items.begin(), items.end());
  }
  void set_items(ValueId target, const std::vector<ValueId>& kv, const char* opname) {
    if (kv.size() % 2 != 0) fail(std::string(opname) + " with an odd number of items");
    Value& t = val(target);
    if (t.kind != Kind::dict) fail(std::string(opname) + " on a " + kind_name(t.kind) + " (only dicts are supported)");
    charge(kv.size());
    t.items.insert(t.items.end(), kv.begin(), kv.end());
  }

  // ---- one opcode; returns true at STOP ----------------------------------------------------------------
  bool step(uint8_t op) {
    switch (op) {
      case PROTO: {
        const uint8_t proto = u8();
        if (proto > 5) fail("unsupported pickle protocol " + std::to_string(proto));
        return false;
      }
      case FRAME: need(le<uint64_t>()); return false;  // frames are an I/O hint; the data follows inline
      case STOP:
        if (stack_.empty()) fail("STOP with an empty stack");
        graph_.root = stack_.back();
        return true;
      case MARK: marks_.push_back(stack_.size()); return false;
      case POP:
        if (!marks_.empty() && marks_.back() == stack_.size()) marks_.pop_back();
        else pop();
        return false;
      case POP_MARK: pop_mark(); return false;
      case DUP: {
        const ValueId t = top();
        push(t);
        return false;
      }

      case NONE: push(make(Kind::none)); return false;
      case NEWTRUE:
      case NEWFALSE: {
        Value v;
        v.kind = Kind::boolean;
        v.boolean = op == NEWTRUE;
        push(make(std::move(v)));
        return false;
      }
      case BININT: push(make_int(le<int32_t>())); return false;
      case BININT1: push(make_int(u8())); return false;
      case BININT2: push(make_int(le<uint16_t>())); return false;
      case LONG1: push_long(u8()); return false;
      case LONG4: {
        const int32_t n = le<int32_t>();
        if (n < 0 || n > (1 << 16)) fail("LONG4 length " + std::to_string(n) + " out of range");
        push_long(uint32_t(n));
        return false;
      }
      case BINFLOAT: {
        Value v;
        v.kind = Kind::floating;
        const uint64_t be = le<uint64_t>();  // stored big-endian
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = (bits << 8) | ((be >> (8 * i)) & 0xff);
        v.floating = std::bit_cast<double>(bits);
        push(make(std::move(v)));
        return false;
      }
      case SHORT_BINUNICODE: push(make_text(Kind::string, take(u8()))); return false;
      case BINUNICODE: push(make_text(Kind::string, take(le<uint32_t>()))); return false;
      case BINUNICODE8: push(make_text(Kind::string, take(le<uint64_t>()))); return false;
      case SHORT_BINSTRING: push(make_text(Kind::bytes, take(u8()))); return false;
      case SHORT_BINBYTES: push(make_text(Kind::bytes, take(u8()))); return false;
      case BINSTRING: {
        const int32_t n = le<int32_t>();
        if (n < 0) fail("negative BINSTRING length");
        push(make_text(Kind::bytes, take(uint32_t(n))));
        return false;
      }
      case BINBYTES: push(make_text(Kind::bytes, take(le<uint32_t>()))); return false;
      case BINBYTES8: push(make_text(Kind::bytes, take(le<uint64_t>()))); return false;

      case EMPTY_TUPLE: push(make(Kind::tuple)); return false;
      case EMPTY_LIST: push(make(Kind::list)); return false;
      case EMPTY_DICT: push(make(Kind::dict)); return false;
      case EMPTY_SET: push(make(Kind::set)); return false;
      case TUPLE1:
      case TUPLE2:
      case TUPLE3: {
        const size_t n = size_t(op - TUPLE1 + 1);
        if (stack_.size() < floor() + n) fail("stack underflow");
        std::vector<ValueId> items(stack_.end() - long(n), stack_.end());
        stack_.resize(stack_.size() - n);
        push(make_seq(Kind::tuple, std::move(items)));
        return false;
      }
      case TUPLE: push(make_seq(Kind::tuple, pop_mark())); return false;
      case LIST: push(make_seq(Kind::list, pop_mark())); return false;
      case FROZENSET: push(make_seq(Kind::set, pop_mark())); return false;
      case DICT: {
        auto kv = pop_mark();
        const ValueId d = make(Kind::dict);
        set_items(d, kv, "DICT");
        push(d);
        return false;
      }
      case APPEND: {
        const ValueId v = pop();
        append_to(top(), {v}, "APPEND");
        return false;
      }
      case APPENDS:
      case ADDITEMS: {
        auto items = pop_mark();
        append_to(top(), items, op == APPENDS ? "APPENDS" : "ADDITEMS");
        return false;
      }
      case SETITEM: {
        const ValueId v = pop(), k = pop();
        set_items(top(), {k, v}, "SETITEM");
        return false;
      }
      case SETITEMS: {
        auto kv = pop_mark();
        set_items(top(), kv, "SETITEMS");
        return false;
      }

      case BINPUT: memo_put(u8()); return false;
      case LONG_BINPUT: memo_put(le<uint32_t>()); return false;
      case MEMOIZE: memo_put(memo_.size()); return false;
      case BINGET: memo_get(u8()); return false;
      case LONG_BINGET: memo_get(le<uint32_t>()); return false;

      case GLOBAL: {
        std::string module = line();
        const std::string name = line();
        push_global(std::move(module), name);
        return false;
      }
      case STACK_GLOBAL: {
        const ValueId name = pop(), module = pop();
        if (val(name).kind != Kind::string || val(module).kind != Kind::string)
          fail("STACK_GLOBAL operands are not strings");
        push_global(val(module).text, val(name).text);
        return false;
      }
      case REDUCE: {
        const ValueId args = pop(), callable = pop();
        push(construct(callable, args, false));
        return false;
      }
      case NEWOBJ: {
        const ValueId args = pop(), cls = pop();
        push(construct(cls, args, true));
        return false;
      }
      case NEWOBJ_EX: {
        const ValueId kwargs = pop(), args = pop(), cls = pop();
        if (val(kwargs).kind != Kind::dict || !val(kwargs).items.empty()) fail("NEWOBJ_EX with keyword arguments");
        push(construct(cls, args, true));
        return false;
      }
      case BUILD: {
        const ValueId state = pop();
        Value& target = val(top());
        if (target.kind != Kind::object && target.kind != Kind::dict)
          fail(std::string("BUILD on a ") + kind_name(target.kind));
        target.state = state;  // an OrderedDict's state holds e.g. state_dict._metadata
        return false;
      }
      case BINPERSID: {
        const ValueId pid = pop();
        ValueId loaded = kNoValue;
        if (persistent_load_) {
          try {
            loaded = persistent_load_(graph_, pid);
          } catch (const Error& e) {
            fail(e.what());
          }
        }
        if (loaded != kNoValue && loaded >= graph_.values.size()) fail("persistent_load returned a bad value");
        push(loaded != kNoValue ? loaded : make_seq(Kind::persistent, {pid}));
        return false;
      }
      default: break;
    }
    if (const char* name = refused_opcode_name(op)) fail(std::string("unsupported pickle opcode ") + name);
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", op);
    fail(std::string("unknown pickle opcode ") + hex);
  }

  void push_long(uint32_t n) {
    std::string raw = take(n);
    // Drop redundant sign-extension bytes so that small values become plain integers.
    while (raw.size() > 1) {
      const auto last = static_cast<uint8_t>(raw.back()), prev = static_cast<uint8_t>(raw[raw.size() - 2]);
      if ((last == 0x00 && !(prev & 0x80)) || (last == 0xff && (prev & 0x80))) raw.pop_back();
      else break;
    }
    if (raw.size() > 8) {
      push(make_text(Kind::big_integer, std::move(raw)));
      return;
    }
    uint64_t u = 0;
    for (size_t i = 0; i < raw.size(); ++i) u |= uint64_t(static_cast<uint8_t>(raw[i])) << (8 * i);
    if (!raw.empty() && raw.size() < 8 && (static_cast<uint8_t>(raw.back()) & 0x80))
      u |= ~uint64_t(0) << (8 * raw.size());  // sign-extend
    push(make_int(std::bit_cast<int64_t>(u)));
  }

  std::span<const uint8_t> bytes_;
  size_t pos_;
  size_t op_offset_ = 0;
  std::span<const AllowedGlobal> allowed_;
  const std::string& what_;
  const PersistentLoad& persistent_load_;
  Limits limits_;
  Graph graph_;
  size_t items_used_ = 0;
  std::vector<ValueId> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint32_t, ValueId> memo_;
};

}  // namespace

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::none: return "None";
    case Kind::boolean: return "bool";
    case Kind::integer:
    case Kind::big_integer: return "int";
    case Kind::floating: return "float";
    case Kind::string: return "str";
    case Kind::bytes: return "bytes";
    case Kind::tuple: return "tuple";
    case Kind::list: return "list";
    case Kind::dict: return "dict";
    case Kind::set: return "set";
    case Kind::global: return "global";
    case Kind::object: return "object";
    case Kind::call: return "call";
    case Kind::persistent: return "persistent id";
  }
  return "?";
}

const Value& Graph::at(ValueId id) const {
  if (id >= values.size()) throw Error("pickle: dangling value reference");
  return values[id];
}

ValueId Graph::dict_get(ValueId dict, std::string_view key) const {
  const Value& d = at(dict);
  if (d.kind != Kind::dict) return kNoValue;
  ValueId found = kNoValue;
  for (size_t i = 0; i + 1 < d.items.size(); i += 2) {
    const Value& k = at(d.items[i]);
    if (k.kind == Kind::string && k.text == key) found = d.items[i + 1];
  }
  return found;
}

Graph unpickle(std::span<const uint8_t> bytes, size_t& pos, std::span<const AllowedGlobal> allowed,
               const std::string& what, const PersistentLoad& persistent_load, const Limits& limits) {
  if (pos > bytes.size()) throw Error(what + ": pickle offset beyond the end of the data");
  Machine m(bytes, pos, allowed, what, persistent_load, limits);
  return m.run(pos);
}

}  // namespace grconv::pickle
