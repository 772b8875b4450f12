// A ROS 1 camera driver's messages as the edge node's ros1: source receives them: the input's first byte picks
// the topic (colour image, depth image, camera_info), the rest is the message body TCPROS carries. roscpp
// deserialises it (sensor_msgs Image / CameraInfo), drivers/ros1 turns it into the view the pairing takes, and
// image_topics decodes it: colour to RGB, depth to metres, camera_info to intrinsics.
// Checks (fuzz/camera_checks.hpp): what is accepted meets the decode's contract, pixel for pixel at the corners.
#include <opencv2/core.hpp>

#include "fuzz/camera_checks.hpp"
#include "fuzz/ros1_wire.hpp"
#include "model/base/error.hpp"

using namespace grconv;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static cv::Mat rgb, depth;  // reused across inputs, as the pairer reuses its decode targets
  if (size < 1) return 0;
  const uint8_t* body = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 3) {
    case 0:
      if (!fuzz::ros1_sequences_fit(fuzz::Ros1Message::image, body, n)) return 0;
      fuzz::ros1_image(body, n, [](const camera::ImageView& v) { fuzz::check_colour(v, rgb); });
      break;
    case 1:
      if (!fuzz::ros1_sequences_fit(fuzz::Ros1Message::image, body, n)) return 0;
      fuzz::ros1_image(body, n, [](const camera::ImageView& v) { fuzz::check_depth(v, depth); });
      break;
    default:
      if (!fuzz::ros1_sequences_fit(fuzz::Ros1Message::camera_info, body, n)) return 0;
      fuzz::ros1_camera_info(body, n, [](const camera::CameraInfoView& v) { fuzz::check_camera_info(v); });
      break;
  }
  return 0;
}
