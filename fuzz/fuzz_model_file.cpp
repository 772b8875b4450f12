// The float model file (model/runtime/format/model_file): header, tensor table, metadata JSON, then the float weights
// checked against the architecture. The harness rewrites the trailing CRC-32 so that mutations reach the
// parser behind it (the CRC check itself is covered by tests/format).
#include <cstring>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/format/crc32.hpp"
#include "model/runtime/format/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> file(data, data + size);
  if (file.size() >= 8) {
    const uint32_t crc = grconv::crc32(file.data(), file.size() - 4);
    std::memcpy(file.data() + file.size() - 4, &crc, 4);
  }
  try {
    const grconv::ModelFile m = grconv::parse_model_file(file, "fuzz.grconv");
    if (m.kind == grconv::ModelKind::float32) (void)grconv::float_weights_from_model_file(m);
  } catch (const grconv::Error&) {
  }
  return 0;
}
