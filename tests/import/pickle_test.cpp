// The restricted unpickler: opcodes, memo, limits, and refusal of anything that could run code.
#include "model/tools/import/pickle.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "import/torch_writer.hpp"
#include "model/base/error.hpp"
#include "model/tools/import/torch_checkpoint.hpp"

namespace grconv::pickle {
namespace {

using ::grconv::testing::PickleWriter;
using ::testing::HasSubstr;

Graph load(const std::vector<uint8_t>& bytes) {
  size_t pos = 0;
  Graph g = unpickle(bytes, pos, torch_checkpoint_allowlist(), "test.pkl");
  EXPECT_EQ(pos, bytes.size());
  return g;
}

std::string load_error(const std::vector<uint8_t>& bytes) {
  try {
    load(bytes);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "unpickling succeeded, an error was expected";
  return {};
}

std::vector<uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

TEST(Pickle, LiteralsOfEveryWidth) {
  PickleWriter p;
  p.proto(2).mark();
  p.integer(7).integer(300).integer(-5).integer(70000).integer(int64_t(1) << 40).integer(-(int64_t(1) << 40));
  p.op(0x8a).op(0);                                          // LONG1 of length 0 == 0
  p.op(0x8a).op(2).op(0xff).op(0x7f);                        // 32767
  p.op(0x8a).op(1).op(0xfe);                                 // -2
  p.floating(0.1).str("héllo").op(0x8c).op(2).raw("ab", 2);  // BINUNICODE, SHORT_BINUNICODE
  p.op('U').op(3).raw("xyz", 3).op('C').op(1).raw("q", 1);   // SHORT_BINSTRING, SHORT_BINBYTES
  p.boolean(true).boolean(false).none();
  p.tuple().stop();
  const Graph g = load(p.bytes);
  const Value& t = g.at(g.root);
  ASSERT_EQ(t.kind, Kind::tuple);
  ASSERT_EQ(t.items.size(), 17u);
  const int64_t ints[] = {7, 300, -5, 70000, int64_t(1) << 40, -(int64_t(1) << 40), 0, 32767, -2};
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(g.at(t.items[i]).kind, Kind::integer) << i;
    EXPECT_EQ(g.at(t.items[i]).integer, ints[i]) << i;
  }
  EXPECT_EQ(g.at(t.items[9]).floating, 0.1);
  EXPECT_EQ(g.at(t.items[10]).text, "héllo");
  EXPECT_EQ(g.at(t.items[11]).text, "ab");
  EXPECT_EQ(g.at(t.items[12]).kind, Kind::bytes);
  EXPECT_EQ(g.at(t.items[12]).text, "xyz");
  EXPECT_EQ(g.at(t.items[13]).text, "q");
  EXPECT_TRUE(g.at(t.items[14]).boolean);
  EXPECT_FALSE(g.at(t.items[15]).boolean);
  EXPECT_EQ(g.at(t.items[16]).kind, Kind::none);
}

TEST(Pickle, BigLong1KeepsItsBytes) {
  PickleWriter p;
  p.proto(2).op(0x8a).op(10);
  for (int i = 0; i < 10; ++i) p.op(uint8_t(i + 1));
  p.stop();
  const Graph g = load(p.bytes);
  EXPECT_EQ(g.at(g.root).kind, Kind::big_integer);
  EXPECT_EQ(g.at(g.root).text, std::string("\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a"));
}

TEST(Pickle, MemoSharesOneValueAndContainersMutateInPlace) {
  PickleWriter body;
  body.empty_list().op(0x94);                                  // MEMOIZE -> slot 0
  body.op('r').le<uint32_t>(1000);                             // LONG_BINPUT 1000 (same list)
  body.integer(1).op('a');                                     // APPEND
  body.op('j').le<uint32_t>(1000).integer(2).op('a').op('0');  // LONG_BINGET, APPEND, POP
  body.op('h').op(0).op('h').op(0).op(0x86).stop();            // (list, list) via BINGET
  PickleWriter p;
  p.proto(4).op(0x95).le<uint64_t>(body.bytes.size()).raw(body.bytes.data(), body.bytes.size());  // FRAME
  const Graph g = load(p.bytes);
  const Value& t = g.at(g.root);
  ASSERT_EQ(t.items.size(), 2u);
  EXPECT_EQ(t.items[0], t.items[1]);  // one object, two references
  EXPECT_EQ(g.at(t.items[0]).items.size(), 2u);
}

TEST(Pickle, OrderedDictAndStackGlobal) {
  PickleWriter p;
  p.proto(4).str("collections").str("OrderedDict").op(0x93).empty_tuple().reduce();
  p.mark().str("a").integer(1).str("b").integer(2).str("a").integer(3).setitems().stop();
  const Graph g = load(p.bytes);
  EXPECT_EQ(g.at(g.root).kind, Kind::dict);
  EXPECT_EQ(g.at(g.dict_get(g.root, "a")).integer, 3);  // the later duplicate wins, as in Python
  EXPECT_EQ(g.at(g.dict_get(g.root, "b")).integer, 2);
  EXPECT_EQ(g.dict_get(g.root, "c"), kNoValue);
}

TEST(Pickle, RefusesOsSystemByName) {
  // The classic exploit: cos\nsystem\n (S'...' tR.
  PickleWriter p;
  p.proto(2).global("os", "system").str("touch /tmp/grconv-pwned").op(0x85).reduce().stop();
  EXPECT_THAT(load_error(p.bytes), HasSubstr("refused pickle global 'os.system'"));
  EXPECT_THAT(load_error(bytes_of("cposix\nsystem\n(S'id'\ntR.")), HasSubstr("'posix.system'"));
}

TEST(Pickle, RefusesEveryOtherGlobal) {
  for (const auto& [module, name] :
       std::vector<std::pair<std::string, std::string>>{{"builtins", "eval"},
                                                        {"builtins", "exec"},
                                                        {"builtins", "getattr"},
                                                        {"__builtin__", "eval"},
                                                        {"subprocess", "Popen"},
                                                        {"torch", "load"},
                                                        {"torch.nn.modules.linear", "Linear"},
                                                        {"torch", "DoubleStorage"},
                                                        {"collections", "defaultdict"},
                                                        {"numpy.core.multiarray", "_reconstruct"}}) {
    PickleWriter p;
    p.proto(2).global(module, name).stop();
    const std::string shown = (module == "__builtin__" ? "builtins" : module) + "." + name;
    EXPECT_THAT(load_error(p.bytes), HasSubstr("refused pickle global '" + shown + "'")) << shown;
  }
  PickleWriter stack_global;  // protocol 4 form
  stack_global.proto(4).str("builtins").str("eval").op(0x93).str("1+1").op(0x85).reduce().stop();
  EXPECT_THAT(load_error(stack_global.bytes), HasSubstr("'builtins.eval'"));
}

TEST(Pickle, RefusesOpcodesThatCallThings) {
  EXPECT_THAT(load_error(bytes_of("\x80\x02(ios\nsystem\nX\x02\x00\x00\x00ls.")), HasSubstr("INST"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02(o.")), HasSubstr("OBJ"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02\x82\x01.")), HasSubstr("EXT1"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02Pfoo\n.")), HasSubstr("PERSID"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02\xff.")), HasSubstr("unknown pickle opcode 0xff"));
}

TEST(Pickle, AllowlistedNamesCannotBeMisused) {
  PickleWriter call_tag;  // a storage class is a value, never a callable
  call_tag.proto(2).global("torch", "FloatStorage").empty_tuple().reduce().stop();
  EXPECT_THAT(load_error(call_tag.bytes), HasSubstr("torch.FloatStorage is not callable"));
  PickleWriter newobj_fn;
  newobj_fn.proto(2).global("torch._utils", "_rebuild_tensor_v2").empty_tuple().newobj().stop();
  EXPECT_THAT(load_error(newobj_fn.bytes), HasSubstr("NEWOBJ on function"));
  PickleWriter reduce_str;  // REDUCE needs an allowlisted global, not any value
  reduce_str.proto(2).str("os.system").empty_tuple().reduce().stop();
  EXPECT_THAT(load_error(reduce_str.bytes), HasSubstr("REDUCE on a str"));
  PickleWriter build_list;
  build_list.proto(2).empty_list().empty_dict().build().stop();
  EXPECT_THAT(load_error(build_list.bytes), HasSubstr("BUILD on a list"));
  PickleWriter setitem_list;
  setitem_list.proto(2).empty_list().str("k").str("v").op('s').stop();
  EXPECT_THAT(load_error(setitem_list.bytes), HasSubstr("SETITEM on a list"));
}

TEST(Pickle, MalformedStreamsFailWithAReason) {
  EXPECT_THAT(load_error(bytes_of("\x80\x02.")), HasSubstr("STOP with an empty stack"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02t.")), HasSubstr("no MARK"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02h\x05.")), HasSubstr("memo slot 5 was never stored"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02K\x01K\x02(s.")), HasSubstr("stack underflow"));
  EXPECT_THAT(load_error(bytes_of("\x80\x09.")), HasSubstr("unsupported pickle protocol 9"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02X\xff\xff\xff\x7f")), HasSubstr("truncated"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02K")), HasSubstr("truncated"));
  EXPECT_THAT(load_error(bytes_of("\x80\x02K\x01")), HasSubstr("truncated"));  // no STOP
  EXPECT_THAT(load_error(bytes_of("\x80\x02"
                                  "cos\nsys")),
              HasSubstr("truncated GLOBAL name"));
  EXPECT_THAT(load_error({}), HasSubstr("no pickle data"));
}

TEST(Pickle, EveryTruncationOfARealisticPickleIsAnError) {
  PickleWriter p;
  p.proto(2).ordered_dict().mark();
  for (int i = 0; i < 5; ++i) {
    p.str("layer" + std::to_string(i) + ".weight").global("torch._utils", "_rebuild_tensor_v2").mark();
    p.mark()
        .str("storage")
        .global("torch", "FloatStorage")
        .str(std::to_string(i))
        .str("cpu")
        .integer(4)
        .tuple()
        .persid();
    p.integer(0).mark().integer(2).integer(2).tuple().mark().integer(2).integer(1).tuple().boolean(false);
    p.ordered_dict().tuple().reduce().put();
  }
  p.setitems().stop();
  load(p.bytes);  // the whole thing is fine
  for (size_t n = 0; n < p.bytes.size(); ++n) {
    const std::vector<uint8_t> cut(p.bytes.begin(), p.bytes.begin() + long(n));
    size_t pos = 0;
    EXPECT_THROW(unpickle(cut, pos, torch_checkpoint_allowlist(), "cut"), Error) << "cut at " << n;
  }
}

TEST(Pickle, DeepNestingAndCyclesAreHarmless) {
  PickleWriter deep;  // 200k nested 1-tuples: no recursion anywhere, so no stack overflow
  deep.proto(2).none();
  for (int i = 0; i < 200000; ++i) deep.op(0x85);
  deep.stop();
  const Graph nested = load(deep.bytes);
  EXPECT_EQ(nested.at(nested.root).kind, Kind::tuple);
  PickleWriter cycle;  // l = []; l.append(l)
  cycle.proto(2).empty_list().put().get(0).op('a').stop();
  const Graph g = load(cycle.bytes);
  EXPECT_EQ(g.at(g.root).items.at(0), g.root);
}

TEST(Pickle, ValueLimitIsEnforced) {
  PickleWriter p;
  p.proto(2).mark();
  for (int i = 0; i < 100; ++i) p.none();
  p.tuple().stop();
  size_t pos = 0;
  Limits limits;
  limits.max_values = 50;
  EXPECT_THROW(unpickle(p.bytes, pos, torch_checkpoint_allowlist(), "big", {}, limits), Error);
}

// About 1 MB of pickle that copies one memoised 250k-item list into a new set 70k times would ask for 1.75e10
// item slots (70 GB): the item budget stops it after a few dozen copies, naming the budget.
TEST(Pickle, CopiesOfALargeContainerExhaustTheItemBudget) {
  PickleWriter p;
  p.proto(2).global("builtins", "set");  // memo 0
  p.empty_list().put();                  // memo 1
  p.none().put().op('0');                // memo 2, popped
  p.mark();
  for (int i = 0; i < 250000; ++i) p.get(2);
  p.appends().op('0');
  for (int i = 0; i < 70000; ++i) p.get(0).get(1).op(0x85).reduce().op('0');  // set((L,)) discarded
  p.none().stop();
  ASSERT_LT(p.bytes.size(), size_t(1) << 20);
  EXPECT_THAT(load_error(p.bytes), HasSubstr("exceeds its item budget (16777216 container items in all"));
}

TEST(Pickle, ItemBudgetCountsOrderedDictCopiesAndAppends) {
  PickleWriter p;
  p.proto(2).empty_dict().put().mark();  // d = {0: None, ..., 49: None}, memo 0
  for (int i = 0; i < 50; ++i) p.integer(i).none();
  p.setitems().op('0');
  p.global("collections", "OrderedDict").get(0).op(0x85).reduce();  // OrderedDict(d): 100 more slots
  p.stop();
  Limits limits;
  limits.max_items = 250;
  size_t pos = 0;
  const Graph g = unpickle(p.bytes, pos, torch_checkpoint_allowlist(), "fits", {}, limits);
  EXPECT_EQ(g.at(g.root).items.size(), 100u);
  limits.max_items = 200;  // 100 (SETITEMS) + 1 (the argument tuple) + 1 (its copy) + 100 (the dict's copy)
  pos = 0;
  try {
    unpickle(p.bytes, pos, torch_checkpoint_allowlist(), "over", {}, limits);
    ADD_FAILURE() << "the copy beyond the budget was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("exceeds its item budget (200 container items"));
  }
}

TEST(Pickle, RandomMutationsNeverCrash) {
  // A miniature fuzz run: each mutated stream must either parse or throw grconv::Error.
  PickleWriter p;
  p.proto(2).ordered_dict().mark();
  for (int i = 0; i < 3; ++i) {
    p.str("k" + std::to_string(i)).global("torch._utils", "_rebuild_tensor_v2").mark();
    p.mark()
        .str("storage")
        .global("torch", "FloatStorage")
        .str(std::to_string(i))
        .str("cpu")
        .integer(4)
        .tuple()
        .persid();
    p.integer(0).mark().integer(4).tuple().mark().integer(1).tuple().boolean(false).ordered_dict().tuple().reduce();
  }
  p.setitems().stop();
  std::mt19937 rng(1234);
  int parsed = 0, refused = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<uint8_t> m = p.bytes;
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % m.size();
      switch (rng() % 3) {
        case 0: m[at] = uint8_t(rng()); break;
        case 1: m.erase(m.begin() + long(at)); break;
        default: m.insert(m.begin() + long(at), uint8_t(rng())); break;
      }
      if (m.empty()) m.push_back(0x80);
    }
    try {
      size_t pos = 0;
      unpickle(m, pos, torch_checkpoint_allowlist(), "mutant");
      ++parsed;
    } catch (const Error&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_EQ(parsed + refused, 20000);
}

}  // namespace
}  // namespace grconv::pickle
