// Cornell pcdNNNNcpos.txt ground truth (model/runtime/io/grasp_files): groups of four "x y" corner lines.
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/grasp_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)grconv::parse_cornell_grasps(grconv::fuzz::text(data, size), "fuzz_cpos.txt");
  } catch (const grconv::Error&) {
  }
  return 0;
}
