// The CAN bus configuration YAML (drivers/can/bus_config): joints, node ids, counts per radian, limits.
#include "drivers/can/bus_config.hpp"
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)grconv::can::parse_bus_config(grconv::fuzz::text(data, size), "fuzz.yaml");
  } catch (const grconv::Error&) {
  }
  return 0;
}
