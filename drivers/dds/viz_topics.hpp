#pragma once
// The topics RViz and image viewers read (docs/visualize.md), with ROS 2's standard types
// (drivers/dds/idl/visualization_msgs.idl, sensor_msgs.idl, geometry_msgs.idl, tf2_msgs.idl) and the QoS each one
// uses. Under a namespace like the grasps (topics::in_namespace), except TF's, which has one name per ROS graph.
#include "drivers/dds/dds.hpp"

namespace grconv::topics {

inline constexpr const char* kOverlay = "rt/grconv/overlay";  // sensor_msgs/Image rgb8, from the edge node
inline constexpr const char* kMarkers = "rt/grconv/markers";  // visualization_msgs/MarkerArray, from the edge node
inline constexpr const char* kTarget = "rt/grconv/target";    // geometry_msgs/PoseStamped, from the controller
inline constexpr const char* kTfStatic = "rt/tf_static";      // tf2_msgs/TFMessage, from the controller

// Overlay and markers: reliable (RViz's default reader is reliable; a best-effort one still matches), volatile,
// keep-last 1: a viewer wants the newest picture, and a slow one never holds the writer's thread for long.
inline constexpr dds::QosSpec kOverlayQos{dds::Reliability::reliable, dds::Durability::volatile_, 1};
inline constexpr dds::QosSpec kMarkersQos{dds::Reliability::reliable, dds::Durability::volatile_, 1};
// The selected grasp: reliable and transient-local, so RViz started later still shows the last target.
inline constexpr dds::QosSpec kTargetQos{dds::Reliability::reliable, dds::Durability::transient_local, 1};
// tf2_ros's StaticTransformBroadcaster QoS: reliable, transient local, keep last 1.
inline constexpr dds::QosSpec kTfStaticQos{dds::Reliability::reliable, dds::Durability::transient_local, 1};

}  // namespace grconv::topics
