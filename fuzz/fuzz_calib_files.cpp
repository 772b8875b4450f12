// Calibration files (calib/calib_file): grconv.camera_intrinsics, grconv.hand_eye and grconv.rgbd_calibration
// (the V4L2 depth camera pair) JSON; the first byte picks which reader gets the rest (0 and 2: intrinsics,
// 1: hand-eye, 3: RGB-D pair).
#include "calib/calib_file.hpp"
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string& path = grconv::fuzz::write_scratch(data + 1, size - 1, ".json");
  try {
    switch (data[0] % 4) {
      case 1: (void)grconv::calib::read_hand_eye(path); break;
      case 3: (void)grconv::calib::read_rgbd_calibration(path); break;
      default: (void)grconv::calib::read_intrinsics(path);
    }
  } catch (const grconv::Error&) {
  }
  return 0;
}
