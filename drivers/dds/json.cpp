#include "drivers/dds/json.hpp"

namespace grconv::msg {

using nlohmann::json;

// Each to_json prints every field and says how many (field_count): a field added to the IDL and its value
// type fails to build here until it is printed and counted.

void to_json(json& j, const Time& t) {
  static_assert(field_count<Time>() == 2, "Time JSON: print every field, then count it");
  j = json{{"sec", t.sec}, {"nanosec", t.nanosec}};
}

void to_json(json& j, const Header& h) {
  static_assert(field_count<Header>() == 2, "Header JSON: print every field, then count it");
  j = json{{"stamp", h.stamp}, {"frame_id", h.frame_id}};
}

void to_json(json& j, const StageLatency& l) {
  static_assert(field_count<StageLatency>() == 6, "StageLatency JSON: print every field, then count it");
  j = json{{"queue_ms", l.queue_ms},   {"preprocess_ms", l.preprocess_ms}, {"network_ms", l.network_ms},
           {"decode_ms", l.decode_ms}, {"deproject_ms", l.deproject_ms},   {"total_ms", l.total_ms}};
}

void to_json(json& j, const Grasp& g) {
  static_assert(field_count<Grasp>() == 11, "Grasp JSON: print every field, then count it");
  j = json{{"u", g.u},
           {"v", g.v},
           {"angle", g.angle},
           {"width_px", g.width_px},
           {"jaw_px", g.jaw_px},
           {"quality", g.quality},
           {"x", g.x},
           {"y", g.y},
           {"z", g.z},
           {"width_m", g.width_m},
           {"depth_valid", g.depth_valid}};
}

void to_json(json& j, const GraspArray& m) {
  static_assert(field_count<GraspArray>() == 12, "GraspArray JSON: print every field, then count it");
  j = json{{"header", m.header},
           {"frame_number", m.frame_number},
           {"camera_id", m.camera_id},
           {"source_frame", m.source_frame},
           {"image_width", m.image_width},
           {"image_height", m.image_height},
           {"roi_x", m.roi_x},
           {"roi_y", m.roi_y},
           {"roi_width", m.roi_width},
           {"roi_height", m.roi_height},
           {"latency", m.latency},
           {"grasps", m.grasps}};
}

void to_json(json& j, const EdgeStatus& m) {
  static_assert(field_count<EdgeStatus>() == 22, "EdgeStatus JSON: print every field, then count it");
  j = json{{"header", m.header},
           {"camera_id", m.camera_id},
           {"source", m.source},
           {"state", m.state},
           {"message", m.message},
           {"model_hash", m.model_hash},
           {"model", m.model},
           {"isa", m.isa},
           {"threads", m.threads},
           {"camera_rate_hz", m.camera_rate_hz},
           {"publish_rate_hz", m.publish_rate_hz},
           {"frames_captured", m.frames_captured},
           {"frames_published", m.frames_published},
           {"frames_dropped", m.frames_dropped},
           {"frames_corrupt", m.frames_corrupt},
           {"frames_failed", m.frames_failed},
           {"window_frames", m.window_frames},
           {"p50", m.p50},
           {"p90", m.p90},
           {"p99", m.p99},
           {"max", m.max},
           {"uptime_s", m.uptime_s}};
}

void to_json(json& j, const JointCommand& m) {
  static_assert(field_count<JointCommand>() == 3, "JointCommand JSON: print every field, then count it");
  j = json{{"mode", m.mode}, {"command", m.command}, {"names", m.names}};
}

void to_json(json& j, const JointState& m) {
  static_assert(field_count<JointState>() == 5, "JointState JSON: print every field, then count it");
  j = json{
      {"header", m.header}, {"name", m.name}, {"position", m.position}, {"velocity", m.velocity}, {"effort", m.effort}};
}

void to_json(json& j, const GripperCommand& m) {
  static_assert(field_count<GripperCommand>() == 6, "GripperCommand JSON: print every field, then count it");
  j = json{{"header", m.header},     {"gripper", m.gripper}, {"command", m.command},
           {"position", m.position}, {"force", m.force},     {"command_id", m.command_id}};
}

void to_json(json& j, const GripperState& m) {
  static_assert(field_count<GripperState>() == 12, "GripperState JSON: print every field, then count it");
  j = json{{"header", m.header}, {"gripper", m.gripper},   {"enabled", m.enabled},   {"calibrated", m.calibrated},
           {"ready", m.ready},   {"moving", m.moving},     {"gripping", m.gripping}, {"missed", m.missed},
           {"error", m.error},   {"position", m.position}, {"force", m.force},       {"command_id", m.command_id}};
}

}  // namespace grconv::msg
