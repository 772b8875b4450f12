#include "drivers/dds/messages.hpp"

#include <cstring>

namespace grconv::msg {
namespace {

// C views borrow the C++ storage: Cyclone only reads a sample while writing it.
char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class T>
void borrow(Seq& seq, const std::vector<T>& v) {
  seq._maximum = seq._length = static_cast<uint32_t>(v.size());
  seq._buffer = const_cast<T*>(v.data());
  seq._release = false;
}

void borrow_strings(dds_sequence_string& seq, const std::vector<std::string>& v, std::vector<char*>& scratch) {
  scratch.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) scratch[i] = borrow(v[i]);
  borrow(seq, scratch);
}

void assign(std::string& out, const char* s) { out.assign(s ? s : ""); }

template <class Seq, class T>
void copy_sequence(const Seq& seq, std::vector<T>& out) {
  out.resize(seq._length);
  if (seq._length) std::memcpy(out.data(), seq._buffer, seq._length * sizeof(T));
}

void copy_strings(const dds_sequence_string& seq, std::vector<std::string>& out) {
  out.resize(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) assign(out[i], seq._buffer[i]);
}

void encode_header(const Header& h, std_msgs_msg_dds__Header_& c) {
  c.stamp.sec = h.stamp.sec;
  c.stamp.nanosec = h.stamp.nanosec;
  c.frame_id = borrow(h.frame_id);
}

void decode_header(const std_msgs_msg_dds__Header_& c, Header& h) {
  h.stamp.sec = c.stamp.sec;
  h.stamp.nanosec = c.stamp.nanosec;
  assign(h.frame_id, c.frame_id);
}

void encode_latency(const StageLatency& l, grconv_msgs_msg_dds__StageLatency_& c) {
  c.queue_ms = l.queue_ms;
  c.preprocess_ms = l.preprocess_ms;
  c.network_ms = l.network_ms;
  c.decode_ms = l.decode_ms;
  c.deproject_ms = l.deproject_ms;
  c.total_ms = l.total_ms;
}

StageLatency decode_latency(const grconv_msgs_msg_dds__StageLatency_& c) {
  return {c.queue_ms, c.preprocess_ms, c.network_ms, c.decode_ms, c.deproject_ms, c.total_ms};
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
  encode_header(m.header, c.header);
  c.frame_number = m.frame_number;
  c.camera_id = borrow(m.camera_id);
  c.source_frame = borrow(m.source_frame);
  c.image_width = m.image_width;
  c.image_height = m.image_height;
  c.roi_x = m.roi_x;
  c.roi_y = m.roi_y;
  c.roi_width = m.roi_width;
  c.roi_height = m.roi_height;
  encode_latency(m.latency, c.latency);
  s.grasps.resize(m.grasps.size());
  for (size_t i = 0; i < m.grasps.size(); ++i) {
    const Grasp& g = m.grasps[i];
    s.grasps[i] = {g.u, g.v, g.angle, g.width_px, g.jaw_px, g.quality, g.x, g.y, g.z, g.width_m, g.depth_valid};
  }
  borrow(c.grasps, s.grasps);
}

void Traits<GraspArray>::decode(const CType& c, GraspArray& m) {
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
  for (uint32_t i = 0; i < c.grasps._length; ++i) {
    const auto& g = c.grasps._buffer[i];
    m.grasps[i] = {g.u, g.v, g.angle, g.width_px, g.jaw_px, g.quality, g.x, g.y, g.z, g.width_m, g.depth_valid};
  }
}

void Traits<EdgeStatus>::encode(const EdgeStatus& m, CType& c, Scratch&) {
  encode_header(m.header, c.header);
  c.camera_id = borrow(m.camera_id);
  c.source = borrow(m.source);
  c.state = borrow(m.state);
  c.message = borrow(m.message);
  c.model_hash = borrow(m.model_hash);
  c.model = borrow(m.model);
  c.isa = borrow(m.isa);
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
  c.mode = m.mode;
  borrow(c.command, m.command);
  borrow_strings(c.names, m.names, s.names);
}

void Traits<JointCommand>::decode(const CType& c, JointCommand& m) {
  m.mode = c.mode;
  copy_sequence(c.command, m.command);
  copy_strings(c.names, m.names);
}

void Traits<JointState>::encode(const JointState& m, CType& c, Scratch& s) {
  encode_header(m.header, c.header);
  borrow_strings(c.name, m.name, s.names);
  borrow(c.position, m.position);
  borrow(c.velocity, m.velocity);
  borrow(c.effort, m.effort);
}

void Traits<JointState>::decode(const CType& c, JointState& m) {
  decode_header(c.header, m.header);
  copy_strings(c.name, m.name);
  copy_sequence(c.position, m.position);
  copy_sequence(c.velocity, m.velocity);
  copy_sequence(c.effort, m.effort);
}

void Traits<GripperCommand>::encode(const GripperCommand& m, CType& c, Scratch&) {
  encode_header(m.header, c.header);
  c.gripper = borrow(m.gripper);
  c.command = m.command;
  c.position = m.position;
  c.force = m.force;
  c.command_id = m.command_id;
}

void Traits<GripperCommand>::decode(const CType& c, GripperCommand& m) {
  decode_header(c.header, m.header);
  assign(m.gripper, c.gripper);
  m.command = c.command;
  m.position = c.position;
  m.force = c.force;
  m.command_id = c.command_id;
}

void Traits<GripperState>::encode(const GripperState& m, CType& c, Scratch&) {
  encode_header(m.header, c.header);
  c.gripper = borrow(m.gripper);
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
