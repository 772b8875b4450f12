// The int8 model file (model/runtime/quant/int8_model_file): container as in fuzz_model_file, then the quantised
// tensors, zero points, multipliers and shifts and their consistency checks (validate_quantized_model).
#include <cstring>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/format/crc32.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/quant/int8_model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> file(data, data + size);
  if (file.size() >= 8) {
    const uint32_t crc = grconv::crc32(file.data(), file.size() - 4);
    std::memcpy(file.data() + file.size() - 4, &crc, 4);
  }
  try {
    const grconv::ModelFile m = grconv::parse_model_file(file, "fuzz.grconv");
    (void)grconv::quant::int8_model_from_file(m);
  } catch (const grconv::Error&) {
  }
  return 0;
}
