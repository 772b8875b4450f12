// The controller's configuration JSON (calib/task/pick_place_config): key overrides, units, validate().
#include "calib/task/pick_place_config.hpp"
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = grconv::fuzz::write_scratch(data, size, ".json");
  try {
    const grconv::task::PickPlaceConfig c = grconv::task::read_pick_place_config(path);
    c.validate();
  } catch (const grconv::Error&) {
  }
  return 0;
}
