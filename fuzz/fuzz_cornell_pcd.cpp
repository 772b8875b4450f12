// Cornell point clouds pcdNNNN.txt (model/runtime/io/grasp_files read_cornell_pcd_depth): ASCII PCD header and
// "x y z rgb index" lines into a depth image (small image, no inpainting, to keep each run cheap).
#include "fuzz/fuzz_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/grasp_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = grconv::fuzz::write_scratch(data, size, ".txt");
  try {
    (void)grconv::read_cornell_pcd_depth(path, 48, 64, false);
  } catch (const grconv::Error&) {
  }
  return 0;
}
