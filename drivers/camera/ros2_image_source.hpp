#pragma once
// ros2:NAMESPACE — a ROS 2 camera driver's topics (realsense2_camera, orbbec_camera, ...) read directly over
// Cyclone DDS, no ROS 2 install: sensor_msgs/Image colour and depth aligned to colour, sensor_msgs/CameraInfo,
// with the sensor-data QoS those drivers publish with (best effort, keep-last 5). Pairing, encodings and
// intrinsics: image_topics.hpp. The spec may name the topics: ros2:NS[,color=TOPIC][,depth=TOPIC][,info=TOPIC].
#include <atomic>
#include <memory>
#include <string>

#include "drivers/camera/image_topics.hpp"
#include "drivers/camera/pairing_source.hpp"
#include "drivers/dds/dds.hpp"
#include "sensor_msgs.h"

namespace grconv::camera {

// A received sample as the pairing takes it (views into the sample: it must outlive them).
ImageView view(const sensor_msgs_msg_dds__Image_& m);
CameraInfoView view(const sensor_msgs_msg_dds__CameraInfo_& m);

class Ros2ImageSource final : public PairingSource {
 public:
  Ros2ImageSource(const std::string& spec_arg, const SourceOptions& options);
  ~Ros2ImageSource() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  void stop() override;

 private:
  bool drain();  // true once a pair is ready

  ImageTopics topics_;
  dds::Participant participant_;
  dds::RawReader colour_reader_, depth_reader_, info_reader_;
  dds::Entity waitset_;
  sensor_msgs_msg_dds__Image_ colour_msg_{}, depth_msg_{};
  sensor_msgs_msg_dds__CameraInfo_ info_msg_{};
  std::atomic<bool> stopping_{false};
};

}  // namespace grconv::camera
