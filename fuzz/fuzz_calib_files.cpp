// Calibration files (calib/calib_file): grconv.camera_intrinsics and grconv.hand_eye JSON; the first byte
// picks which reader gets the rest.
#include "calib/calib_file.hpp"
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string& path = grconv::fuzz::write_scratch(data + 1, size - 1, ".json");
  try {
    if (data[0] & 1) (void)grconv::calib::read_hand_eye(path);
    else (void)grconv::calib::read_intrinsics(path);
  } catch (const grconv::Error&) {
  }
  return 0;
}
