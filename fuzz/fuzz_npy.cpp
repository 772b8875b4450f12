// .npy byte images (model/runtime/io/npy): header dict, dtype, shape and data size checks, then conversion to float.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const grconv::NpyArray a = grconv::parse_npy(grconv::fuzz::bytes(data, size), "fuzz.npy");
    if (a.bytes.size() <= (size_t(1) << 24)) (void)a.to_float();
  } catch (const grconv::Error&) {
  }
  return 0;
}
