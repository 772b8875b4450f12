#pragma once
// ros2:NAMESPACE — a ROS 2 camera driver's topics (realsense2_camera, orbbec_camera, ...) read directly over
// Cyclone DDS, no ROS 2 install: sensor_msgs/Image colour and depth aligned to colour, sensor_msgs/CameraInfo
// (camera_topic_types.hpp: ROS 2's CDR, frame_id unbounded so that the pairer names a long one), best effort as
// those drivers publish, keep-last 1. Pairing, encodings and intrinsics: image_topics.hpp. The spec may name the
// topics: ros2:NS[,color=TOPIC][,depth=TOPIC][,info=TOPIC].
#include <atomic>
#include <memory>
#include <string>

#include "drivers/camera/ros2/camera_topic_types.hpp"
#include "drivers/camera/image_topics.hpp"
#include "drivers/camera/pairing_source.hpp"
#include "drivers/dds/dds.hpp"

namespace grconv::camera {

// A received sample as the pairing takes it (views into the sample: it must outlive them).
ImageView view(const CameraImage& m);
CameraInfoView view(const CameraInfoSample& m);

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
  CameraImage colour_msg_{}, depth_msg_{};
  CameraInfoSample info_msg_{};
  std::atomic<bool> stopping_{false};
};

// Adds "ros2:NAMESPACE" to open_source() (frame_source.hpp).
void add_ros2_source_kind();

}  // namespace grconv::camera
