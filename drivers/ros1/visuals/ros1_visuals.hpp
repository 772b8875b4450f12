#pragma once
// The ROS 1 side of what RViz and rqt read (docs/visualize.md), with no ROS type in this header: the callers
// hand over the DDS C structs they already filled for ROS 2, and these classes publish the same content with
// ROS 1's standard types (md5-exact, from Debian's headers) and ros1/grconv_msgs. Topics are ROS 1 names
// ("/grconv/overlay", "/cam1/grconv/markers"); the master comes from $ROS_MASTER_URI.
#include <cstdint>
#include <memory>
#include <string>

#include "geometry_msgs.h"
#include "grconv_grasps.h"
#include "sensor_msgs.h"
#include "visualization_msgs.h"

namespace grconv::ros1 {

// The ROS 1 name of one of our DDS topics: "rt/cam1/grconv/grasps" -> "/cam1/grconv/grasps".
std::string ros1_topic(const std::string& dds_topic);

// The edge node's topics: grasps (grconv_msgs/GraspArray), overlay (sensor_msgs/Image), markers
// (visualization_msgs/MarkerArray). Every publish converts into a message kept from the last call; roscpp's
// serialisation still allocates per message (this runs on the edge node's visual thread, not the frame path).
class EdgeVisuals {
 public:
  // Throws grconv::Error when no master answers at ROS_MASTER_URI.
  EdgeVisuals(const std::string& grasps_topic, const std::string& overlay_topic, const std::string& markers_topic);
  ~EdgeVisuals();
  EdgeVisuals(const EdgeVisuals&) = delete;
  EdgeVisuals& operator=(const EdgeVisuals&) = delete;

  void publish_grasps(const grconv_msgs_msg_dds__GraspArray_& m);
  void publish_overlay(const sensor_msgs_msg_dds__Image_& m);
  void publish_markers(const visualization_msgs_msg_dds__MarkerArray_& m);
  uint32_t subscribers() const;  // on all three topics together

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The controller's: /tf_static (tf2_msgs/TFMessage, latched, as tf2_ros's static broadcaster) and the selected
// grasp (geometry_msgs/PoseStamped, latched so that RViz started later shows it).
class FrameVisuals {
 public:
  // Throws grconv::Error when no master answers at ROS_MASTER_URI.
  explicit FrameVisuals(const std::string& target_topic);
  ~FrameVisuals();
  FrameVisuals(const FrameVisuals&) = delete;
  FrameVisuals& operator=(const FrameVisuals&) = delete;

  void publish_transform(const geometry_msgs_msg_dds__TransformStamped_& t);
  void publish_target(const geometry_msgs_msg_dds__PoseStamped_& m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grconv::ros1
