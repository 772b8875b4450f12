// A ROS 2 camera driver's samples as the edge node's ros2: source receives them over Cyclone DDS: the input's
// first byte picks the topic (colour image, depth image, camera_info), the rest is the serialized payload a
// peer's DATA submessage carries (the 4-byte CDR encapsulation header, then CDR). It takes Cyclone's own receive
// path for the types the ros2: source reads (drivers/camera/ros2/camera_topic_types.hpp): ddsi_serdata_from_ser_iov
// (which checks the CDR against the type: lengths against the data, string terminators) and ddsi_serdata_to_sample
// (what dds_take does); then the source's view of the sample and image_topics' decoding.
// Checks (fuzz/camera_checks.hpp): what is accepted meets the decode's contract, pixel for pixel at the corners;
// a delivered sample's strings are there.
#include <cstring>

#include "drivers/camera/ros2/ros2_image_source.hpp"
#include "fuzz/camera_checks.hpp"
#include "fuzz/camera_wire.hpp"

using namespace grconv;
using fuzz::require;

namespace {

template <class Sample, class Use>
void receive(fuzz::RawWireEndpoint& endpoint, const uint8_t* data, size_t size, Use&& use) {
  const ddsi_sertype* type = endpoint.sertype();
  ddsrt_iovec_t iov;
  iov.iov_base = const_cast<uint8_t*>(data);
  iov.iov_len = size;
  ddsi_serdata* sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size);
  if (!sd) return;  // Cyclone drops it: no reader ever sees this sample
  Sample sample{};
  const bool delivered = ddsi_serdata_to_sample(sd, &sample, nullptr, nullptr);
  ddsi_serdata_unref(sd);
  if (delivered) {
    require(sample.header.frame_id != nullptr);
    use(sample);
  }
  ddsi_sertype_free_sample(type, &sample, DDS_FREE_CONTENTS);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::CameraWireTypes types;
  static cv::Mat rgb, depth;
  if (size < 1) return 0;
  const uint8_t* payload = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 3) {
    case 0:
      receive<camera::CameraImage>(types.image, payload, n,
                                   [](const camera::CameraImage& m) { fuzz::check_colour(camera::view(m), rgb); });
      break;
    case 1:
      receive<camera::CameraImage>(types.image, payload, n,
                                   [](const camera::CameraImage& m) { fuzz::check_depth(camera::view(m), depth); });
      break;
    default:
      receive<camera::CameraInfoSample>(types.camera_info, payload, n, [](const camera::CameraInfoSample& m) {
        fuzz::check_camera_info(camera::view(m));
      });
      break;
  }
  return 0;
}
