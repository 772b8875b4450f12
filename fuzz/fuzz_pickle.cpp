// The restricted unpickler alone (model/tools/import/pickle) with the checkpoint allowlist: every opcode, memo and
// stack rule, without the container around it so mutations stay inside the pickle.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/tools/import/pickle.hpp"
#include "model/tools/import/torch_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  grconv::pickle::Limits limits;
  limits.max_values = 1 << 16;  // keeps hostile inputs cheap; the limit logic is the same
  limits.max_memo = 1 << 16;
  try {
    size_t pos = 0;
    const grconv::pickle::Graph g = grconv::pickle::unpickle(grconv::fuzz::bytes(data, size), pos,
                                                             grconv::torch_checkpoint_allowlist(), "fuzz.pkl", {},
                                                             limits);
    if (pos > size) __builtin_trap();  // the reader must stop inside the input
    if (g.root != grconv::pickle::kNoValue) (void)g.at(g.root);
  } catch (const grconv::Error&) {
  }
  return 0;
}
