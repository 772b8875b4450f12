// A synthetic scene's camera.json (model/base/scene_camera), read by the edge node and the controller.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = grconv::fuzz::write_scratch(data, size, ".json");
  try {
    (void)grconv::synth::read_scene_camera(path);
  } catch (const grconv::Error&) {
  }
  return 0;
}
