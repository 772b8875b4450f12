#pragma once
// What the controller tells RViz and MoveIt: where the camera is (rt/tf_static, tf2_msgs/TFMessage: the base
// frame → the camera's optical frame from the hand-eye calibration, with tf2_ros's static-broadcaster QoS) and
// the grasp it selected (rt/<camera>/grconv/target, geometry_msgs/PoseStamped in the base frame, the gripper's
// TCP pose at the grasp). The camera's frame is the one its grasps name: when an array names another frame than
// the last one published, the transform goes out again under that name.
#include <Eigen/Geometry>

#include <array>
#include <functional>
#include <string>

#include "drivers/dds/dds.hpp"
#include "geometry_msgs.h"
#include "tf2_msgs.h"

namespace grconv::controller {

struct FramePublisherOptions {
  std::string base_frame = "base";                          // Baxter's base link
  std::string camera_frame = "camera_color_optical_frame";  // grconv-edge's default --frame-id
  std::string target_topic;                                 // empty: topics::kTarget
  // Where the same samples also go (grconv-controller --ros1-publish: drivers/ros1/visuals).
  std::function<void(const geometry_msgs_msg_dds__TransformStamped_&)> also_transform;
  std::function<void(const geometry_msgs_msg_dds__PoseStamped_&)> also_target;
};

class FramePublisher {
 public:
  // Creates the writers and publishes the camera's transform; throws grconv::Error for a frame name that is
  // empty, longer than a Header's frame_id holds, or not printable.
  FramePublisher(const dds::Participant& participant, const Eigen::Isometry3d& base_T_camera,
                 const FramePublisherOptions& options);

  // The camera's frame as a grasp array names it ("" keeps the current one); republishes the transform when it
  // changed. A name that is not a valid frame name is ignored (false).
  bool use_camera_frame(const std::string& frame_id, int64_t wall_ns);
  void publish_target(const Eigen::Isometry3d& base_T_tcp, int64_t wall_ns);

  const std::string& camera_frame() const { return camera_frame_; }
  uint64_t transforms_published() const { return transforms_; }
  uint64_t targets_published() const { return targets_; }

 private:
  void publish_transform(int64_t wall_ns);

  Eigen::Isometry3d base_T_camera_;
  FramePublisherOptions options_;
  std::string base_frame_, camera_frame_;
  dds::RawWriter tf_writer_, target_writer_;
  uint64_t transforms_ = 0, targets_ = 0;
};

// A TF frame name a Header can carry: 1..128 printable ASCII bytes, no space.
bool valid_frame_name(const std::string& name);

}  // namespace grconv::controller
