#include "drivers/dds/messages.hpp"

#include <cstring>
#include <type_traits>

#include "model/base/error.hpp"

namespace grconv::msg {
namespace {

// Each conversion below states how many fields it converts (static_assert over field_count): a field added
// to the IDL struct fails to build here until the conversion handles it and the count says so.

// C views borrow the C++ number buffers (Cyclone only reads a sample while writing it); strings are copied
// into the structs' bounded char arrays. Longer data than the IDL allows is refused here, with the field's
// name, rather than by dds_write's bare "bad parameter".
[[noreturn]] void too_long(const char* field, size_t size, size_t bound, const char* unit) {
  throw Error(std::string(field) + ": " + std::to_string(size) + " " + unit + ", more than its bound of " +
              std::to_string(bound) + " (drivers/dds/idl)");
}

void check_string(const std::string& s, size_t bound, const char* field) {
  if (s.size() > bound) too_long(field, s.size(), bound, "bytes");
  if (std::memchr(s.data(), '\0', s.size()))
    throw Error(std::string(field) + ": contains a NUL byte (a DDS string ends at its first NUL)");
}

template <size_t N>
void copy_bounded(char (&dst)[N], const std::string& s, const char* field) {
  check_string(s, N - 1, field);
  std::memcpy(dst, s.data(), s.size());
  dst[s.size()] = '\0';
}

template <class Seq, class T>
void borrow(Seq& seq, const std::vector<T>& v, size_t bound, const char* field) {
  if (v.size() > bound) too_long(field, v.size(), bound, "elements");
  seq._maximum = seq._length = static_cast<uint32_t>(v.size());
  seq._buffer = const_cast<T*>(v.data());
  seq._release = false;
}

// A sequence of string<kMaxJointName>: its C elements are char[kMaxJointName + 1], packed in `scratch`.
template <class Seq>
void copy_names(Seq& seq, const std::vector<std::string>& v, std::vector<char>& scratch, size_t bound,
                const char* field) {
  using Slot = std::remove_pointer_t<decltype(seq._buffer)>;
  static_assert(sizeof(Slot) == kMaxJointName + 1);
  if (v.size() > bound) too_long(field, v.size(), bound, "names");
  scratch.resize(v.size() * sizeof(Slot));
  for (size_t i = 0; i < v.size(); ++i) {
    check_string(v[i], kMaxJointName, field);
    char* slot = scratch.data() + i * sizeof(Slot);
    std::memcpy(slot, v[i].data(), v[i].size());
    slot[v[i].size()] = '\0';
  }
  seq._maximum = seq._length = static_cast<uint32_t>(v.size());
  seq._buffer = reinterpret_cast<Slot*>(scratch.data());
  seq._release = false;
}

template <size_t N>
void assign(std::string& out, const char (&s)[N]) {
  out.assign(s, strnlen(s, N));
}

template <class Seq, class T>
void copy_sequence(const Seq& seq, std::vector<T>& out) {
  out.resize(seq._length);
  if (seq._length) std::memcpy(out.data(), seq._buffer, seq._length * sizeof(T));
}

template <class Seq>
void copy_names(const Seq& seq, std::vector<std::string>& out) {
  out.resize(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) assign(out[i], seq._buffer[i]);
}

void encode_header(const Header& h, std_msgs_msg_dds__Header_& c, const char* field) {
  static_assert(field_count<std_msgs_msg_dds__Header_>() == 2, "encode_header: convert every field, then count it");
  static_assert(field_count<builtin_interfaces_msg_dds__Time_>() == 2,
                "encode_header: convert every stamp field, then count it");
  c.stamp.sec = h.stamp.sec;
  c.stamp.nanosec = h.stamp.nanosec;
  copy_bounded(c.frame_id, h.frame_id, field);
}

void decode_header(const std_msgs_msg_dds__Header_& c, Header& h) {
  static_assert(field_count<std_msgs_msg_dds__Header_>() == 2, "decode_header: convert every field, then count it");
  static_assert(field_count<builtin_interfaces_msg_dds__Time_>() == 2,
                "decode_header: convert every stamp field, then count it");
  h.stamp.sec = c.stamp.sec;
  h.stamp.nanosec = c.stamp.nanosec;
  assign(h.frame_id, c.frame_id);
}

void encode_latency(const StageLatency& l, grconv_msgs_msg_dds__StageLatency_& c) {
  static_assert(field_count<grconv_msgs_msg_dds__StageLatency_>() == 6,
                "encode_latency: convert every field, then count it");
  c.queue_ms = l.queue_ms;
  c.preprocess_ms = l.preprocess_ms;
  c.network_ms = l.network_ms;
  c.decode_ms = l.decode_ms;
  c.deproject_ms = l.deproject_ms;
  c.total_ms = l.total_ms;
}

StageLatency decode_latency(const grconv_msgs_msg_dds__StageLatency_& c) {
  static_assert(field_count<grconv_msgs_msg_dds__StageLatency_>() == 6,
                "decode_latency: convert every field, then count it");
  return {c.queue_ms, c.preprocess_ms, c.network_ms, c.decode_ms, c.deproject_ms, c.total_ms};
}

grconv_msgs_msg_dds__Grasp_ encode_grasp(const Grasp& g) {
  static_assert(field_count<grconv_msgs_msg_dds__Grasp_>() == 11, "encode_grasp: convert every field, then count it");
  return {g.u, g.v, g.angle, g.width_px, g.jaw_px, g.quality, g.x, g.y, g.z, g.width_m, g.depth_valid};
}

Grasp decode_grasp(const grconv_msgs_msg_dds__Grasp_& g) {
  static_assert(field_count<grconv_msgs_msg_dds__Grasp_>() == 11, "decode_grasp: convert every field, then count it");
  return {g.u, g.v, g.angle, g.width_px, g.jaw_px, g.quality, g.x, g.y, g.z, g.width_m, g.depth_valid};
}

}  // namespace

Time Time::from_ns(int64_t ns) {
  int64_t sec = ns / 1'000'000'000;
  int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  return {static_cast<int32_t>(sec), static_cast<uint32_t>(rem)};
}

void Traits<GraspArray>::encode(const GraspArray& m, CType& c, Scratch& s) {
  static_assert(field_count<CType>() == 12, "GraspArray encode: convert every field, then count it");
  encode_header(m.header, c.header, "GraspArray.header.frame_id");
  c.frame_number = m.frame_number;
  copy_bounded(c.camera_id, m.camera_id, "GraspArray.camera_id");
  copy_bounded(c.source_frame, m.source_frame, "GraspArray.source_frame");
  c.image_width = m.image_width;
  c.image_height = m.image_height;
  c.roi_x = m.roi_x;
  c.roi_y = m.roi_y;
  c.roi_width = m.roi_width;
  c.roi_height = m.roi_height;
  encode_latency(m.latency, c.latency);
  if (m.grasps.size() > kMaxGrasps) too_long("GraspArray.grasps", m.grasps.size(), kMaxGrasps, "grasps");
  s.grasps.resize(m.grasps.size());
  for (size_t i = 0; i < m.grasps.size(); ++i) s.grasps[i] = encode_grasp(m.grasps[i]);
  borrow(c.grasps, s.grasps, kMaxGrasps, "GraspArray.grasps");
}

void Traits<GraspArray>::decode(const CType& c, GraspArray& m) {
  static_assert(field_count<CType>() == 12, "GraspArray decode: convert every field, then count it");
  decode_header(c.header, m.header);
  m.frame_number = c.frame_number;
  assign(m.camera_id, c.camera_id);
  assign(m.source_frame, c.source_frame);
  m.image_width = c.image_width;
  m.image_height = c.image_height;
  m.roi_x = c.roi_x;
  m.roi_y = c.roi_y;
  m.roi_width = c.roi_width;
  m.roi_height = c.roi_height;
  m.latency = decode_latency(c.latency);
  m.grasps.resize(c.grasps._length);
  for (uint32_t i = 0; i < c.grasps._length; ++i) m.grasps[i] = decode_grasp(c.grasps._buffer[i]);
}

void Traits<EdgeStatus>::encode(const EdgeStatus& m, CType& c, Scratch&) {
  static_assert(field_count<CType>() == 22, "EdgeStatus encode: convert every field, then count it");
  encode_header(m.header, c.header, "EdgeStatus.header.frame_id");
  copy_bounded(c.camera_id, m.camera_id, "EdgeStatus.camera_id");
  copy_bounded(c.source, m.source, "EdgeStatus.source");
  copy_bounded(c.state, m.state, "EdgeStatus.state");
  copy_bounded(c.message, m.message, "EdgeStatus.message");
  copy_bounded(c.model_hash, m.model_hash, "EdgeStatus.model_hash");
  copy_bounded(c.model, m.model, "EdgeStatus.model");
  copy_bounded(c.isa, m.isa, "EdgeStatus.isa");
  c.threads = m.threads;
  c.camera_rate_hz = m.camera_rate_hz;
  c.publish_rate_hz = m.publish_rate_hz;
  c.frames_captured = m.frames_captured;
  c.frames_published = m.frames_published;
  c.frames_dropped = m.frames_dropped;
  c.frames_corrupt = m.frames_corrupt;
  c.frames_failed = m.frames_failed;
  c.window_frames = m.window_frames;
  encode_latency(m.p50, c.p50);
  encode_latency(m.p90, c.p90);
  encode_latency(m.p99, c.p99);
  encode_latency(m.max, c.max);
  c.uptime_s = m.uptime_s;
}

void Traits<EdgeStatus>::decode(const CType& c, EdgeStatus& m) {
  static_assert(field_count<CType>() == 22, "EdgeStatus decode: convert every field, then count it");
  decode_header(c.header, m.header);
  assign(m.camera_id, c.camera_id);
  assign(m.source, c.source);
  assign(m.state, c.state);
  assign(m.message, c.message);
  assign(m.model_hash, c.model_hash);
  assign(m.model, c.model);
  assign(m.isa, c.isa);
  m.threads = c.threads;
  m.camera_rate_hz = c.camera_rate_hz;
  m.publish_rate_hz = c.publish_rate_hz;
  m.frames_captured = c.frames_captured;
  m.frames_published = c.frames_published;
  m.frames_dropped = c.frames_dropped;
  m.frames_corrupt = c.frames_corrupt;
  m.frames_failed = c.frames_failed;
  m.window_frames = c.window_frames;
  m.p50 = decode_latency(c.p50);
  m.p90 = decode_latency(c.p90);
  m.p99 = decode_latency(c.p99);
  m.max = decode_latency(c.max);
  m.uptime_s = c.uptime_s;
}

void Traits<JointCommand>::encode(const JointCommand& m, CType& c, Scratch& s) {
  static_assert(field_count<CType>() == 3, "JointCommand encode: convert every field, then count it");
  c.mode = m.mode;
  borrow(c.command, m.command, kMaxCommandJoints, "JointCommand.command");
  copy_names(c.names, m.names, s.names, kMaxCommandJoints, "JointCommand.names");
}

void Traits<JointCommand>::decode(const CType& c, JointCommand& m) {
  static_assert(field_count<CType>() == 3, "JointCommand decode: convert every field, then count it");
  m.mode = c.mode;
  copy_sequence(c.command, m.command);
  copy_names(c.names, m.names);
}

void Traits<JointState>::encode(const JointState& m, CType& c, Scratch& s) {
  static_assert(field_count<CType>() == 5, "JointState encode: convert every field, then count it");
  encode_header(m.header, c.header, "JointState.header.frame_id");
  copy_names(c.name, m.name, s.names, kMaxStateJoints, "JointState.name");
  borrow(c.position, m.position, kMaxStateJoints, "JointState.position");
  borrow(c.velocity, m.velocity, kMaxStateJoints, "JointState.velocity");
  borrow(c.effort, m.effort, kMaxStateJoints, "JointState.effort");
}

void Traits<JointState>::decode(const CType& c, JointState& m) {
  static_assert(field_count<CType>() == 5, "JointState decode: convert every field, then count it");
  decode_header(c.header, m.header);
  copy_names(c.name, m.name);
  copy_sequence(c.position, m.position);
  copy_sequence(c.velocity, m.velocity);
  copy_sequence(c.effort, m.effort);
}

void Traits<GripperCommand>::encode(const GripperCommand& m, CType& c, Scratch&) {
  static_assert(field_count<CType>() == 6, "GripperCommand encode: convert every field, then count it");
  encode_header(m.header, c.header, "GripperCommand.header.frame_id");
  copy_bounded(c.gripper, m.gripper, "GripperCommand.gripper");
  c.command = m.command;
  c.position = m.position;
  c.force = m.force;
  c.command_id = m.command_id;
}

void Traits<GripperCommand>::decode(const CType& c, GripperCommand& m) {
  static_assert(field_count<CType>() == 6, "GripperCommand decode: convert every field, then count it");
  decode_header(c.header, m.header);
  assign(m.gripper, c.gripper);
  m.command = c.command;
  m.position = c.position;
  m.force = c.force;
  m.command_id = c.command_id;
}

void Traits<GripperState>::encode(const GripperState& m, CType& c, Scratch&) {
  static_assert(field_count<CType>() == 12, "GripperState encode: convert every field, then count it");
  encode_header(m.header, c.header, "GripperState.header.frame_id");
  copy_bounded(c.gripper, m.gripper, "GripperState.gripper");
  c.enabled = m.enabled;
  c.calibrated = m.calibrated;
  c.ready = m.ready;
  c.moving = m.moving;
  c.gripping = m.gripping;
  c.missed = m.missed;
  c.error = m.error;
  c.position = m.position;
  c.force = m.force;
  c.command_id = m.command_id;
}

void Traits<GripperState>::decode(const CType& c, GripperState& m) {
  static_assert(field_count<CType>() == 12, "GripperState decode: convert every field, then count it");
  decode_header(c.header, m.header);
  assign(m.gripper, c.gripper);
  m.enabled = c.enabled;
  m.calibrated = c.calibrated;
  m.ready = c.ready;
  m.moving = c.moving;
  m.gripping = c.gripping;
  m.missed = c.missed;
  m.error = c.error;
  m.position = c.position;
  m.force = c.force;
  m.command_id = c.command_id;
}

}  // namespace grconv::msg
