#include "drivers/dds/received.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace grconv::msg {
namespace {

// Each check below counts the fields it has judged, those that need no check included (field_count): a field
// added to the IDL fails to build here until someone decides what a peer may send in it.

// The reason is only formatted on refusal: the accepting path allocates nothing.
bool refuse(std::string* why, const char* field, const char* problem, double value) {
  if (why) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", value);
    *why = std::string(field) + " " + problem + " (" + buf + ")";
  }
  return false;
}

bool refuse(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

bool finite(double v, const char* field, std::string* why) {
  return std::isfinite(v) || refuse(why, field, "is not finite", v);
}

bool in_range(double v, double lo, double hi, const char* field, std::string* why) {
  if (!finite(v, field, why)) return false;
  if (v < lo || v > hi) {
    char range[64];
    std::snprintf(range, sizeof range, "is outside [%g, %g]", lo, hi);
    return refuse(why, field, range, v);
  }
  return true;
}

bool valid_latency(const StageLatency& l, const char* field, std::string* why) {
  static_assert(field_count<StageLatency>() == 6, "valid(StageLatency): judge every field, then count it");
  const float values[] = {l.queue_ms, l.preprocess_ms, l.network_ms, l.decode_ms, l.deproject_ms, l.total_ms};
  for (float v : values)
    if (!std::isfinite(v)) return refuse(why, field, "has a non-finite stage time", v);
  return true;
}

bool valid_names(const std::vector<std::string>& names, size_t bound, const char* field, std::string* why) {
  if (names.size() > bound) return refuse(why, field, "has more names than its bound", double(names.size()));
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) return refuse(why, std::string(field) + "[" + std::to_string(i) + "] is empty");
    for (size_t k = 0; k < i; ++k)
      if (names[k] == names[i]) return refuse(why, std::string(field) + " names '" + names[i] + "' twice");
  }
  return true;
}

bool all_finite(const std::vector<double>& v, const char* field, std::string* why) {
  for (double x : v)
    if (!std::isfinite(x)) return refuse(why, field, "has a non-finite value", x);
  return true;
}

}  // namespace

bool valid(const Header& h, std::string* why) {
  static_assert(field_count<Header>() == 2, "valid(Header): judge every field, then count it");  // frame_id: any
  return h.stamp.nanosec < 1'000'000'000u || refuse(why, "header.stamp.nanosec", "is not below 1e9", h.stamp.nanosec);
}

bool valid(const GraspArray& m, std::string* why) {
  // frame_number, camera_id, source_frame, the image size and the roi: any value is safe to read.
  static_assert(field_count<GraspArray>() == 12, "valid(GraspArray): judge every field, then count it");
  static_assert(field_count<Grasp>() == 11, "valid(Grasp): judge every field, then count it");
  if (!valid(m.header, why)) return false;
  if (m.grasps.size() > kMaxGrasps)
    return refuse(why, "grasps", "has more grasps than its bound", double(m.grasps.size()));
  if (!valid_latency(m.latency, "latency", why)) return false;
  constexpr double kHalfPi = std::numbers::pi / 2 + 1e-6;  // float rounding of +-pi/2
  for (const Grasp& g : m.grasps) {
    if (!finite(g.u, "grasp.u", why) || !finite(g.v, "grasp.v", why) || !finite(g.quality, "grasp.quality", why) ||
        !in_range(g.angle, -kHalfPi, kHalfPi, "grasp.angle", why) || !finite(g.width_px, "grasp.width_px", why) ||
        !finite(g.jaw_px, "grasp.jaw_px", why))
      return false;
    if (!g.depth_valid) continue;
    if (!finite(g.x, "grasp.x", why) || !finite(g.y, "grasp.y", why) || !finite(g.z, "grasp.z", why) ||
        !finite(g.width_m, "grasp.width_m", why))
      return false;
    if (!(g.z > 0)) return refuse(why, "grasp.z", "is not in front of the camera", g.z);
  }
  return true;
}

bool valid(const JointState& m, std::string* why) {
  static_assert(field_count<JointState>() == 5, "valid(JointState): judge every field, then count it");
  if (!valid(m.header, why) || !valid_names(m.name, kMaxStateJoints, "name", why)) return false;
  const size_t n = m.name.size();
  if (m.position.size() != n)
    return refuse(why, "position", "does not have one value per name", double(m.position.size()));
  if (!m.velocity.empty() && m.velocity.size() != n)
    return refuse(why, "velocity", "has neither one value per name nor none", double(m.velocity.size()));
  if (!m.effort.empty() && m.effort.size() != n)
    return refuse(why, "effort", "has neither one value per name nor none", double(m.effort.size()));
  return all_finite(m.position, "position", why) && all_finite(m.velocity, "velocity", why) &&
         all_finite(m.effort, "effort", why);
}

bool valid(const GripperState& m, std::string* why) {
  // gripper, the flags and command_id: any value is safe to read.
  static_assert(field_count<GripperState>() == 12, "valid(GripperState): judge every field, then count it");
  return valid(m.header, why) && in_range(m.position, 0, 100, "position", why) &&
         in_range(m.force, 0, 100, "force", why);
}

bool valid(const JointCommand& m, std::string* why) {
  static_assert(field_count<JointCommand>() == 3, "valid(JointCommand): judge every field, then count it");
  switch (m.mode) {
    case JointCommand::position:
    case JointCommand::velocity:
    case JointCommand::torque:
    case JointCommand::raw_position: break;
    default: return refuse(why, "mode", "is not a JointCommand mode", m.mode);
  }
  if (!valid_names(m.names, kMaxCommandJoints, "names", why)) return false;
  if (m.command.size() != m.names.size())
    return refuse(why, "command", "does not have one value per name", double(m.command.size()));
  return all_finite(m.command, "command", why);
}

bool valid(const GripperCommand& m, std::string* why) {
  // gripper and command_id: any value is safe to read.
  static_assert(field_count<GripperCommand>() == 6, "valid(GripperCommand): judge every field, then count it");
  if (!valid(m.header, why)) return false;
  switch (m.command) {
    case GripperCommand::go:
    case GripperCommand::stop:
    case GripperCommand::calibrate: break;
    default: return refuse(why, "command", "is not a GripperCommand command", m.command);
  }
  return in_range(m.position, 0, 100, "position", why) && in_range(m.force, 0, 100, "force", why);
}

bool valid(const EdgeStatus& m, std::string* why) {
  // camera_id, source, message, model_hash, model, isa, threads and the frame counts: any value is safe to read.
  static_assert(field_count<EdgeStatus>() == 22, "valid(EdgeStatus): judge every field, then count it");
  if (!valid(m.header, why)) return false;
  static constexpr const char* kStates[] = {"starting", "running", "waiting-for-source", "finished", "error"};
  bool known = false;
  for (const char* s : kStates) known = known || m.state == s;
  if (!known) return refuse(why, "state '" + m.state + "' is not an EdgeStatus state");
  return in_range(m.camera_rate_hz, 0, HUGE_VAL, "camera_rate_hz", why) &&
         in_range(m.publish_rate_hz, 0, HUGE_VAL, "publish_rate_hz", why) && valid_latency(m.p50, "p50", why) &&
         valid_latency(m.p90, "p90", why) && valid_latency(m.p99, "p99", why) && valid_latency(m.max, "max", why) &&
         in_range(m.uptime_s, 0, HUGE_VAL, "uptime_s", why);
}

}  // namespace grconv::msg
