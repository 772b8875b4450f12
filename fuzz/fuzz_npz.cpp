// .npz archives (model/runtime/io/npy read_npz): the zip container via libzip, member names, every member's .npy image.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = grconv::fuzz::write_scratch(data, size, ".npz");
  try {
    (void)grconv::read_npz(path);
  } catch (const grconv::Error&) {
  }
  return 0;
}
