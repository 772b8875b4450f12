#pragma once
// CAN bus configurations that are not the bundled Baxter limb's, for the tests of arms with other joints.
#include <fstream>
#include <string>

namespace grconv::testing {

// Three drives and no gripper (a small gantry: x, y in metres, a yaw axis): not Baxter-shaped.
inline std::string three_joint_bus_yaml() {
  return R"(bus:
  sync_period_ms: 10
  heartbeat_period_ms: 20
  heartbeat_timeout_ms: 150
  boot_timeout_ms: 3000
  sdo_timeout_ms: 200
  enable_timeout_ms: 2000
nodes:
  - {name: x, node_id: 1, unit: m, counts_per_unit: 1000000, min: 0.0, max: 0.5, max_velocity: 0.2, following_error_window: 0.02}
  - {name: y, node_id: 2, unit: m, counts_per_unit: 1000000, min: 0.0, max: 0.4, max_velocity: 0.2, following_error_window: 0.02}
  - {name: yaw, node_id: 3, encoder_counts_per_rev: 131072, gear_ratio: 50, min: -3.0, max: 3.0, max_velocity: 2.0, following_error_window: 0.2}
)";
}

// The bundled left limb's bus without its gripper node: Baxter's seven joints only.
inline std::string baxter_bus_without_gripper_yaml() {
  std::ifstream in(std::string(GRCONV_SOURCE_DIR) + "/drivers/can/config/baxter_left.yaml");
  std::string text, line;
  while (std::getline(in, line))
    if (line.find("_gripper") == std::string::npos) text += line + "\n";
  return text;
}

// Writes `text` to `path`; returns the path.
inline std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace grconv::testing
