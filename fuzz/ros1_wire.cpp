#include "fuzz/ros1_wire.hpp"

#include <baxter_core_msgs/AssemblyState.h>
#include <baxter_core_msgs/EndEffectorState.h>
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <cstring>
#include <initializer_list>

#include "drivers/ros1/ros1_image_views.hpp"

namespace grconv::fuzz {
namespace {

namespace ser = ros::serialization;

// The wire layout of a message, as far as lengths go: runs of fixed-size fields (`fixed` bytes), strings,
// and sequences of strings, doubles or bytes.
enum class Field { fixed_bytes, string, strings, doubles, bytes };
struct Item {
  Field field;
  size_t fixed = 0;
};

bool sequences_fit(const uint8_t* data, size_t size, std::initializer_list<Item> layout) {
  size_t at = 0;
  auto length = [&](uint32_t& n) {
    if (size - at < 4) return false;
    std::memcpy(&n, data + at, 4);
    at += 4;
    return true;
  };
  for (const Item& item : layout) {
    uint32_t n = 0;
    switch (item.field) {
      case Field::fixed_bytes: at += item.fixed; break;
      case Field::string:
        if (!length(n)) return true;  // short: roscpp finds that itself, before allocating anything
        at += n;
        break;
      case Field::strings:
        if (!length(n)) return true;
        if (n > (size - at) / 4) return false;  // each string needs at least its length
        for (uint32_t i = 0; i < n; ++i) {
          uint32_t len = 0;
          if (!length(len)) return true;
          at += len;
          if (at > size) return true;
        }
        break;
      case Field::doubles:
        if (!length(n)) return true;
        if (n > (size - at) / 8) return false;
        at += size_t(n) * 8;
        break;
      case Field::bytes:
        if (!length(n)) return true;
        if (n > size - at) return false;
        at += n;
        break;
    }
    if (at > size) return true;
  }
  return true;
}

constexpr Item kHeader[] = {{Field::fixed_bytes, 12}, {Field::string}};  // seq, stamp; frame_id

template <class Message>
bool deserialize(const uint8_t* data, size_t size, Message& m) {  // as roscpp's MessageDeserializer
  ser::IStream in(const_cast<uint8_t*>(data), uint32_t(size));
  try {
    ser::deserialize(in, m);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

template <class Message>
std::vector<uint8_t> serialize(const Message& m) {
  std::vector<uint8_t> out(ser::serializationLength(m));
  ser::OStream s(out.data(), uint32_t(out.size()));
  ser::serialize(s, m);
  return out;
}

ros::Time ros_time(int64_t ns) {
  ros::Time t;
  t.fromNSec(uint64_t(ns));
  return t;
}

}  // namespace

bool ros1_sequences_fit(Ros1Message type, const uint8_t* data, size_t size) {
  const Item h0 = kHeader[0], h1 = kHeader[1];
  switch (type) {
    case Ros1Message::image:  // header, height, width, encoding, is_bigendian, step, data
      return sequences_fit(data, size,
                           {h0, h1, {Field::fixed_bytes, 8}, {Field::string}, {Field::fixed_bytes, 5}, {Field::bytes}});
    case Ros1Message::camera_info:  // header, height, width, distortion_model, D; K, R, P, binning, roi: fixed
      return sequences_fit(data, size, {h0, h1, {Field::fixed_bytes, 8}, {Field::string}, {Field::doubles}});
    case Ros1Message::joint_state:  // header, name, position, velocity, effort
      return sequences_fit(data, size,
                           {h0, h1, {Field::strings}, {Field::doubles}, {Field::doubles}, {Field::doubles}});
    case Ros1Message::assembly_state:      // fixed size
    case Ros1Message::end_effector_state:  // strings only (read after their bytes are checked)
      return true;
  }
  return true;
}

bool ros1_image(const uint8_t* data, size_t size, const std::function<void(const camera::ImageView&)>& use) {
  ros1::BoundedImage m;  // as the subscriber reads it
  if (!deserialize(data, size, m)) return false;
  use(ros1::view(m));
  return true;
}

bool ros1_camera_info(const uint8_t* data, size_t size, const std::function<void(const camera::CameraInfoView&)>& use) {
  sensor_msgs::CameraInfo m;
  if (!deserialize(data, size, m)) return false;
  use(ros1::view(m));
  return true;
}

bool ros1_joint_state(const uint8_t* data, size_t size, std::vector<std::string>& names,
                      std::vector<double>& positions) {
  sensor_msgs::JointState m;
  if (!deserialize(data, size, m)) return false;
  names = m.name;
  positions = m.position;
  return true;
}

std::vector<uint8_t> ros1_serialize_image(const camera::ImageView& v) {
  sensor_msgs::Image out;
  out.header.stamp = ros_time(v.stamp_ns);
  out.header.frame_id.assign(v.frame_id.data(), v.frame_id.size());
  out.width = v.width;
  out.height = v.height;
  out.step = v.step;
  out.encoding.assign(v.encoding.data(), v.encoding.size());
  out.is_bigendian = v.big_endian;
  out.data.assign(v.data, v.data + v.size);
  return serialize(out);
}

std::vector<uint8_t> ros1_serialize_camera_info(int64_t stamp_ns, const std::string& frame_id, uint32_t width,
                                                uint32_t height, const double (&k)[9], const double (&d)[5]) {
  sensor_msgs::CameraInfo i;
  i.header.stamp = ros_time(stamp_ns);
  i.header.frame_id = frame_id;
  i.width = width;
  i.height = height;
  i.distortion_model = "plumb_bob";
  i.D.assign(d, d + 5);
  std::copy(k, k + 9, i.K.begin());
  i.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  i.P = {k[0], 0, k[2], 0, 0, k[4], k[5], 0, 0, 0, 1, 0};
  return serialize(i);
}

std::vector<uint8_t> ros1_serialize_joint_state(int64_t stamp_ns, const std::vector<std::string>& names,
                                                const std::vector<double>& positions) {
  sensor_msgs::JointState m;
  m.header.stamp = ros_time(stamp_ns);
  m.name = names;
  m.position = positions;
  m.velocity.assign(positions.size(), 0.0);
  m.effort.assign(positions.size(), 0.0);
  return serialize(m);
}

std::vector<uint8_t> ros1_serialize_assembly_state(const Ros1AssemblyState& s) {
  baxter_core_msgs::AssemblyState m;
  m.ready = s.ready;
  m.enabled = s.enabled;
  m.stopped = s.stopped;
  m.error = s.error;
  m.estop_button = s.estop_button;
  m.estop_source = s.estop_source;
  return serialize(m);
}

std::vector<uint8_t> ros1_serialize_end_effector_state(const Ros1GripperState& s) {
  baxter_core_msgs::EndEffectorState m;
  m.timestamp = ros_time(s.stamp_ns);
  m.id = s.id;
  m.enabled = s.enabled;
  m.calibrated = s.calibrated;
  m.ready = s.ready;
  m.moving = s.moving;
  m.gripping = s.gripping;
  m.missed = s.missed;
  m.error = s.error;
  m.reverse = s.reverse;
  m.position = s.position;
  m.force = s.force;
  m.state = s.state;
  m.command = s.command;
  m.command_sender = s.command_sender;
  m.command_sequence = s.command_sequence;
  return serialize(m);
}

}  // namespace grconv::fuzz
