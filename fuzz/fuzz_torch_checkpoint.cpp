// PyTorch checkpoints (model/tools/import/torch_checkpoint): legacy and zip containers, the restricted unpickler,
// storages and tensor views.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/tools/import/torch_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)grconv::parse_torch_checkpoint(grconv::fuzz::bytes(data, size), "fuzz.pt");
  } catch (const grconv::Error&) {
  }
  return 0;
}
