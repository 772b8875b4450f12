#pragma once
// ros1:NAMESPACE — a ROS 1 camera driver's topics (realsense2_camera's rs_camera.launch with align_depth:=true,
// ...) through roscpp: the same topics, encodings, pairing and counting as ros2: (image_topics.hpp). The master
// is ROS_MASTER_URI; the spec may name the topics: ros1:NS[,color=TOPIC][,depth=TOPIC][,info=TOPIC].
#include <atomic>
#include <memory>
#include <string>

#include "drivers/camera/image_topics.hpp"
#include "drivers/camera/pairing_source.hpp"

namespace grconv::ros1 {
class Ros1ImageSubscriber;
}

namespace grconv::camera {

class Ros1ImageSource final : public PairingSource {
 public:
  Ros1ImageSource(const std::string& spec_arg, const SourceOptions& options);
  ~Ros1ImageSource() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  void stop() override;

 private:
  ImageTopics topics_;
  std::unique_ptr<ros1::Ros1ImageSubscriber> subscriber_;
  std::atomic<bool> stopping_{false};
};

// Adds "ros1:NAMESPACE" to open_source() (frame_source.hpp).
void add_ros1_source_kind();

}  // namespace grconv::camera
