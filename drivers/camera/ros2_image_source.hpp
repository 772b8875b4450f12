#pragma once
// ros2:NAMESPACE — a ROS 2 camera driver's topics (realsense2_camera, orbbec_camera, ...) read directly over
// Cyclone DDS, no ROS 2 install: sensor_msgs/Image colour and depth aligned to colour, sensor_msgs/CameraInfo,
// with the sensor-data QoS those drivers publish with (best effort, keep-last 5). Pairing, encodings and
// intrinsics: image_topics.hpp. The spec may name the topics: ros2:NS[,color=TOPIC][,depth=TOPIC][,info=TOPIC].
#include <atomic>
#include <memory>
#include <string>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/image_topics.hpp"
#include "drivers/dds/dds.hpp"
#include "sensor_msgs.h"

namespace grconv::camera {

// "camera,depth=/d" → realsense topics under /camera with the depth topic replaced. Throws grconv::Error.
ImageTopics parse_ros2_topics(const std::string& spec_arg);

class Ros2ImageSource final : public FrameSource {
 public:
  Ros2ImageSource(const std::string& spec_arg, const SourceOptions& options);
  ~Ros2ImageSource() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  void stop() override;
  bool waiting() const override;

 private:
  bool drain();  // true once a pair is ready
  void account();

  ImageTopics topics_;
  dds::Participant participant_;
  dds::RawReader colour_reader_, depth_reader_, info_reader_;
  dds::Entity waitset_;
  sensor_msgs_msg_dds__Image_ colour_msg_{}, depth_msg_{};
  sensor_msgs_msg_dds__CameraInfo_ info_msg_{};
  RgbdPairer pairer_;
  uint64_t accounted_dropped_ = 0, accounted_rejected_ = 0, logged_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int64_t> last_delivery_mono_ns_{0}, period_ns_{0};
};

}  // namespace grconv::camera
