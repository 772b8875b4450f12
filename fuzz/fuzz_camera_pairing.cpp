// A ROS 1 camera driver's stream as the edge node's ros1: source pairs it: the input's first byte picks the
// pairer's settings (crop mode and size, nominal rate), the rest is a sequence of messages, each a topic byte
// (colour, depth, camera_info), a 16-bit little-endian length and the body TCPROS carries. roscpp deserialises
// each, drivers/ros1 makes its view, and the RgbdPairer takes it (decode, stamps, sizes, intrinsics), handing
// out every pair that becomes ready, as PairingSource does. So the fuzzer chooses stamps (jumps, repeats,
// reversals), sizes, encodings and camera_info changes in any order.
// Checks: a pair is two images of one size with intrinsics of that size and a crop inside it, stamped later
// than the pair before; every drop and rejection is counted, with its reason; nothing escapes the pairer.
#include <algorithm>
#include <cstring>

#include "drivers/camera/image_topics.hpp"
#include "fuzz/camera_checks.hpp"
#include "fuzz/ros1_wire.hpp"

using namespace grconv;

namespace {

void check_pair(const camera::Frame& f, int crop_size, int64_t& last_stamp) {
  using fuzz::require;
  const cv::Mat& rgb = f.image.rgb;
  const cv::Mat& depth = f.image.depth;
  require(rgb.type() == CV_8UC3 && depth.type() == CV_32FC1 && rgb.size() == depth.size() && !rgb.empty());
  require(f.intrinsics.width == rgb.cols && f.intrinsics.height == rgb.rows);
  require(f.intrinsics.fx > 0 && f.intrinsics.fy > 0);
  require(rgb.cols >= crop_size && rgb.rows >= crop_size);
  require(f.crop.size > 0 && f.crop.top >= 0 && f.crop.left >= 0 && f.crop.top + f.crop.size <= rgb.rows &&
          f.crop.left + f.crop.size <= rgb.cols);
  require(f.capture_wall_ns > last_stamp);
  last_stamp = f.capture_wall_ns;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // The crop modes a camera stream takes at any aspect ratio (full needs a square stream).
  constexpr camera::CropMode kCrops[] = {camera::CropMode::automatic, camera::CropMode::centre,
                                         camera::CropMode::dataset};
  constexpr int kCropSizes[] = {8, 16, 24, 224};
  constexpr double kRates[] = {30, 15, 60, 6};
  const camera::CropMode crop = kCrops[data[0] % 3];
  const int crop_size = kCropSizes[(data[0] >> 2) % 4];
  camera::RgbdPairer pairer(kRates[(data[0] >> 4) % 4], crop, crop_size);
  camera::Frame frame;
  int64_t last_stamp = INT64_MIN;
  uint64_t problems = 0;
  size_t at = 1;
  while (size - at >= 3) {
    const uint8_t topic = data[at] % 3;
    uint16_t len;
    std::memcpy(&len, data + at + 1, 2);
    at += 3;
    const size_t n = std::min<size_t>(len, size - at);
    const uint8_t* body = data + at;
    at += n;
    if (topic == 2) {
      if (!fuzz::ros1_sequences_fit(fuzz::Ros1Message::camera_info, body, n)) continue;
      fuzz::ros1_camera_info(body, n, [&](const camera::CameraInfoView& v) { pairer.on_camera_info(v); });
    } else {
      if (!fuzz::ros1_sequences_fit(fuzz::Ros1Message::image, body, n)) continue;
      fuzz::ros1_image(body, n, [&](const camera::ImageView& v) {
        if (topic == 0) pairer.on_colour(v);
        else pairer.on_depth(v);
      });
    }
    // Every problem is counted and named, each with its own line.
    fuzz::require(pairer.problems() >= problems);
    if (pairer.problems() > problems) fuzz::require(!pairer.last_problem().empty());
    problems = pairer.problems();
    if (pairer.pair_ready()) {
      fuzz::require(pairer.take_pair(frame));
      check_pair(frame, crop_size, last_stamp);
    }
    fuzz::require(!pairer.take_pair(frame));  // nothing more until the next pair
  }
  return 0;
}
