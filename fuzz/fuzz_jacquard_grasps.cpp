// Jacquard *_grasps.txt ground truth (model/runtime/io/grasp_files): "x;y;theta;w;h" lines, at two scales.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/grasp_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const double scale = size > 0 && (data[0] & 1) ? 224.0 / 1024.0 : 1.0;
  try {
    (void)grconv::parse_jacquard_grasps(grconv::fuzz::text(data, size), "fuzz_grasps.txt", scale);
  } catch (const grconv::Error&) {
  }
  return 0;
}
