#include "grconv-controller/frame_publisher.hpp"

#include <algorithm>
#include <cstring>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "model/base/error.hpp"

namespace grconv::controller {
namespace {

builtin_interfaces_msg_dds__Time_ stamp(int64_t wall_ns) {
  const msg::Time t = msg::Time::from_ns(wall_ns);
  return {t.sec, t.nanosec};
}

void set_frame_id(std_msgs_msg_dds__Header_& h, const std::string& id) {
  const size_t n = std::min(id.size(), sizeof h.frame_id - 1);
  std::memcpy(h.frame_id, id.data(), n);
  h.frame_id[n] = '\0';
}

geometry_msgs_msg_dds__Quaternion_ quaternion(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one of the two equal rotations, always the same one
  return {q.x(), q.y(), q.z(), q.w()};
}

void check_frame(const std::string& name, const char* what) {
  if (!valid_frame_name(name))
    throw Error(std::string(what) + " '" + name + "': a TF frame name is 1.." + std::to_string(msg::kMaxFrameId) +
                " printable bytes without spaces");
}

}  // namespace

bool valid_frame_name(const std::string& name) {
  return !name.empty() && name.size() <= msg::kMaxFrameId &&
         std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 127; });
}

FramePublisher::FramePublisher(const dds::Participant& participant, const Eigen::Isometry3d& base_T_camera,
                               const FramePublisherOptions& options)
    : base_T_camera_(base_T_camera),
      options_(options),
      base_frame_(options.base_frame),
      camera_frame_(options.camera_frame),
      tf_writer_(participant, &tf2_msgs_msg_dds__TFMessage__desc, topics::kTfStatic, topics::kTfStaticQos),
      target_writer_(participant, &geometry_msgs_msg_dds__PoseStamped__desc,
                     options.target_topic.empty() ? topics::kTarget : options.target_topic, topics::kTargetQos) {
  check_frame(base_frame_, "--base-frame");
  check_frame(camera_frame_, "--camera-frame");
  publish_transform(dds::wall_time_ns());
}

bool FramePublisher::use_camera_frame(const std::string& frame_id, int64_t wall_ns) {
  if (frame_id.empty() || frame_id == camera_frame_) return true;
  if (!valid_frame_name(frame_id)) return false;
  camera_frame_ = frame_id;
  publish_transform(wall_ns);
  return true;
}

void FramePublisher::publish_transform(int64_t wall_ns) {
  geometry_msgs_msg_dds__TransformStamped_ t{};
  t.header.stamp = stamp(wall_ns);
  set_frame_id(t.header, base_frame_);
  t.child_frame_id = camera_frame_.data();
  const Eigen::Vector3d p = base_T_camera_.translation();
  t.transform.translation = {p.x(), p.y(), p.z()};
  t.transform.rotation = quaternion(base_T_camera_.linear());
  tf2_msgs_msg_dds__TFMessage_ m{};
  m.transforms._buffer = &t;
  m.transforms._length = m.transforms._maximum = 1;
  m.transforms._release = false;
  tf_writer_.write(&m);
  if (options_.also_transform) options_.also_transform(t);
  ++transforms_;
}

void FramePublisher::publish_target(const Eigen::Isometry3d& base_T_tcp, int64_t wall_ns) {
  geometry_msgs_msg_dds__PoseStamped_ m{};
  m.header.stamp = stamp(wall_ns);
  set_frame_id(m.header, base_frame_);
  const Eigen::Vector3d p = base_T_tcp.translation();
  m.pose.position = {p.x(), p.y(), p.z()};
  m.pose.orientation = quaternion(base_T_tcp.linear());
  target_writer_.write(&m);
  if (options_.also_target) options_.also_target(m);
  ++targets_;
}

}  // namespace grconv::controller
