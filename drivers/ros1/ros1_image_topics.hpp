#pragma once
// A ROS 1 camera driver's image topics through roscpp (sensor_msgs/Image colour and aligned depth,
// sensor_msgs/CameraInfo), with no ROS type in this header: the subscriber hands each message to the caller as
// a view (drivers/camera/views/image_views.hpp), on the caller's thread, from spin_once(); the publisher sends views.
#include <functional>
#include <memory>
#include <string>

#include "drivers/camera/views/image_views.hpp"

namespace grconv::ros1 {

struct ImageCallbacks {
  std::function<void(const camera::ImageView&)> colour, depth;
  std::function<void(const camera::CameraInfoView&)> camera_info;
};

// Images queued per topic (roscpp's subscriber queue): the bound on what a peer's images cost in memory.
inline constexpr uint32_t kImageQueue = 1;

class Ros1ImageSubscriber {
 public:
  // Throws grconv::Error when no master answers at ROS_MASTER_URI.
  Ros1ImageSubscriber(const std::string& colour_topic, const std::string& depth_topic,
                      const std::string& camera_info_topic, ImageCallbacks callbacks);
  ~Ros1ImageSubscriber();
  Ros1ImageSubscriber(const Ros1ImageSubscriber&) = delete;
  Ros1ImageSubscriber& operator=(const Ros1ImageSubscriber&) = delete;

  // Runs the callback of the next message that arrived, waiting up to timeout_s for one.
  void spin_once(double timeout_s);
  // Thread-safe: a blocked spin_once() returns.
  void wake();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The CameraInfo a publisher sends: plumb_bob with 5 coefficients, R identity, P = [K | 0].
struct CameraInfoOut {
  uint32_t width = 0, height = 0;
  double k[9] = {};
  double d[5] = {};
};

class Ros1ImagePublisher {
 public:
  // Throws grconv::Error when no master answers at ROS_MASTER_URI.
  Ros1ImagePublisher(const std::string& colour_topic, const std::string& depth_topic,
                     const std::string& camera_info_topic);
  ~Ros1ImagePublisher();
  Ros1ImagePublisher(const Ros1ImagePublisher&) = delete;
  Ros1ImagePublisher& operator=(const Ros1ImagePublisher&) = delete;

  uint32_t subscribers() const;  // on the colour topic
  void publish(const camera::ImageView& colour, const camera::ImageView& depth, const CameraInfoOut& info);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grconv::ros1
