#include "drivers/ros1/visuals/ros1_visuals.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "drivers/dds/field_count.hpp"
#include "drivers/ros1/baxter_topics.hpp"
#include "grconv_msgs/GraspArray.h"
#include "model/base/error.hpp"

namespace grconv::ros1 {
namespace {

void require_master(const char* who) {
  if (!ros::master::check())
    throw Error(std::string(who) + ": no ROS master answers at " + ros::master::getURI() +
                " (set ROS_MASTER_URI, and ROS_IP to this machine's address)");
}

ros::Time to_ros(const builtin_interfaces_msg_dds__Time_& t) { return ros::Time(uint32_t(t.sec), t.nanosec); }

void header(std_msgs::Header& out, const std_msgs_msg_dds__Header_& in) {
  static_assert(msg::field_count<std_msgs_msg_dds__Header_>() == 2, "ROS 1 header: copy every field, then count it");
  out.stamp = to_ros(in.stamp);
  out.frame_id = in.frame_id;
}

const char* str(const char* s) { return s ? s : ""; }

geometry_msgs::Point point(const geometry_msgs_msg_dds__Point_& p) {
  geometry_msgs::Point out;
  out.x = p.x;
  out.y = p.y;
  out.z = p.z;
  return out;
}

geometry_msgs::Quaternion quaternion(const geometry_msgs_msg_dds__Quaternion_& q) {
  geometry_msgs::Quaternion out;
  out.x = q.x;
  out.y = q.y;
  out.z = q.z;
  out.w = q.w;
  return out;
}

std_msgs::ColorRGBA colour(const std_msgs_msg_dds__ColorRGBA_& c) {
  std_msgs::ColorRGBA out;
  out.r = c.r;
  out.g = c.g;
  out.b = c.b;
  out.a = c.a;
  return out;
}

}  // namespace

std::string ros1_topic(const std::string& dds_topic) {
  return dds_topic.rfind("rt/", 0) == 0 ? dds_topic.substr(2) : dds_topic;
}

struct EdgeVisuals::Impl {
  std::unique_ptr<ros::NodeHandle> node;
  ros::Publisher grasps, overlay, markers;
  grconv_msgs::GraspArray grasps_msg;
  sensor_msgs::Image image_msg;
  visualization_msgs::MarkerArray markers_msg;
};

EdgeVisuals::EdgeVisuals(const std::string& grasps_topic, const std::string& overlay_topic,
                         const std::string& markers_topic)
    : impl_(std::make_unique<Impl>()) {
  init_node("grconv_edge");
  require_master("grconv-edge --ros1-publish");
  Impl& m = *impl_;
  m.node = std::make_unique<ros::NodeHandle>();
  m.grasps = m.node->advertise<grconv_msgs::GraspArray>(grasps_topic, 1);
  m.overlay = m.node->advertise<sensor_msgs::Image>(overlay_topic, 1);
  m.markers = m.node->advertise<visualization_msgs::MarkerArray>(markers_topic, 1);
}

EdgeVisuals::~EdgeVisuals() = default;

uint32_t EdgeVisuals::subscribers() const {
  return impl_->grasps.getNumSubscribers() + impl_->overlay.getNumSubscribers() + impl_->markers.getNumSubscribers();
}

void EdgeVisuals::publish_grasps(const grconv_msgs_msg_dds__GraspArray_& in) {
  // ros1/grconv_msgs has the IDL's fields (ros1_grconv_msgs_match_ros2, rosidl_check_grconv_msgs); these count
  // what is copied, so a field added to the IDL fails to build here until it is copied too.
  static_assert(msg::field_count<grconv_msgs_msg_dds__GraspArray_>() == 12,
                "ROS 1 GraspArray: copy every field, then count it");
  static_assert(msg::field_count<grconv_msgs_msg_dds__StageLatency_>() == 6,
                "ROS 1 StageLatency: copy every field, then count it");
  static_assert(msg::field_count<grconv_msgs_msg_dds__Grasp_>() == 11, "ROS 1 Grasp: copy every field, then count it");
  grconv_msgs::GraspArray& out = impl_->grasps_msg;
  header(out.header, in.header);
  out.frame_number = in.frame_number;
  out.camera_id = in.camera_id;
  out.source_frame = in.source_frame;
  out.image_width = in.image_width;
  out.image_height = in.image_height;
  out.roi_x = in.roi_x;
  out.roi_y = in.roi_y;
  out.roi_width = in.roi_width;
  out.roi_height = in.roi_height;
  const auto& l = in.latency;
  out.latency.queue_ms = l.queue_ms;
  out.latency.preprocess_ms = l.preprocess_ms;
  out.latency.network_ms = l.network_ms;
  out.latency.decode_ms = l.decode_ms;
  out.latency.deproject_ms = l.deproject_ms;
  out.latency.total_ms = l.total_ms;
  out.grasps.resize(in.grasps._length);
  for (uint32_t i = 0; i < in.grasps._length; ++i) {
    const auto& g = in.grasps._buffer[i];
    auto& o = out.grasps[i];
    o.u = g.u;
    o.v = g.v;
    o.angle = g.angle;
    o.width_px = g.width_px;
    o.jaw_px = g.jaw_px;
    o.quality = g.quality;
    o.x = g.x;
    o.y = g.y;
    o.z = g.z;
    o.width_m = g.width_m;
    o.depth_valid = g.depth_valid;
  }
  impl_->grasps.publish(out);
}

void EdgeVisuals::publish_overlay(const sensor_msgs_msg_dds__Image_& in) {
  sensor_msgs::Image& out = impl_->image_msg;
  header(out.header, in.header);
  out.height = in.height;
  out.width = in.width;
  out.encoding = str(in.encoding);
  out.is_bigendian = in.is_bigendian;
  out.step = in.step;
  out.data.assign(in.data._buffer, in.data._buffer + in.data._length);
  impl_->overlay.publish(out);
}

void EdgeVisuals::publish_markers(const visualization_msgs_msg_dds__MarkerArray_& in) {
  visualization_msgs::MarkerArray& out = impl_->markers_msg;
  out.markers.resize(in.markers._length);
  for (uint32_t i = 0; i < in.markers._length; ++i) {
    const auto& m = in.markers._buffer[i];
    auto& o = out.markers[i];
    header(o.header, m.header);
    o.ns = str(m.ns);
    o.id = m.id;
    o.type = m.type;
    o.action = m.action;
    o.pose.position = point(m.pose.position);
    o.pose.orientation = quaternion(m.pose.orientation);
    o.scale.x = m.scale.x;
    o.scale.y = m.scale.y;
    o.scale.z = m.scale.z;
    o.color = colour(m.color);
    o.lifetime = ros::Duration(m.lifetime.sec, int32_t(m.lifetime.nanosec));
    o.frame_locked = m.frame_locked;
    o.points.resize(m.points._length);
    for (uint32_t k = 0; k < m.points._length; ++k) o.points[k] = point(m.points._buffer[k]);
    o.colors.resize(m.colors._length);
    for (uint32_t k = 0; k < m.colors._length; ++k) o.colors[k] = colour(m.colors._buffer[k]);
    o.text = str(m.text);
    o.mesh_resource = str(m.mesh_resource);
    o.mesh_use_embedded_materials = m.mesh_use_embedded_materials;
  }
  impl_->markers.publish(out);
}

struct FrameVisuals::Impl {
  std::unique_ptr<ros::NodeHandle> node;
  ros::Publisher tf, target;
};

FrameVisuals::FrameVisuals(const std::string& target_topic) : impl_(std::make_unique<Impl>()) {
  init_node("grconv_controller");
  require_master("grconv-controller --ros1-publish");
  Impl& m = *impl_;
  m.node = std::make_unique<ros::NodeHandle>();
  m.tf = m.node->advertise<tf2_msgs::TFMessage>("/tf_static", 1, /*latch=*/true);
  m.target = m.node->advertise<geometry_msgs::PoseStamped>(target_topic, 1, /*latch=*/true);
}

FrameVisuals::~FrameVisuals() = default;

void FrameVisuals::publish_transform(const geometry_msgs_msg_dds__TransformStamped_& t) {
  tf2_msgs::TFMessage msg;
  geometry_msgs::TransformStamped out;
  header(out.header, t.header);
  out.child_frame_id = str(t.child_frame_id);
  out.transform.translation.x = t.transform.translation.x;
  out.transform.translation.y = t.transform.translation.y;
  out.transform.translation.z = t.transform.translation.z;
  out.transform.rotation = quaternion(t.transform.rotation);
  msg.transforms.push_back(out);
  impl_->tf.publish(msg);
}

void FrameVisuals::publish_target(const geometry_msgs_msg_dds__PoseStamped_& in) {
  geometry_msgs::PoseStamped out;
  header(out.header, in.header);
  out.pose.position = point(in.pose.position);
  out.pose.orientation = quaternion(in.pose.orientation);
  impl_->target.publish(out);
}

}  // namespace grconv::ros1
