#pragma once
// The CAN joint bus in configuration: timing, and one CiA 402 node per joint (Baxter s0 s1 e0 e1 w0 w1 w2) plus
// the gripper, each with its node id and its unit conversion (SI ↔ encoder counts). Loaded from YAML
// (drivers/can/config/baxter_left.yaml is the bundled one; docs/can.md lists every key).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace grconv::can {

struct NodeConfig {
  std::string name;            // joint name as the controller knows it: "left_s0" … "left_w2", "left_gripper"
  std::uint8_t node_id = 0;    // CANopen node id 1..127
  std::string unit = "rad";    // "rad" (revolute joint) or "m" (linear axis, e.g. the gripper)
  double counts_per_unit = 0;  // encoder counts per rad (or per m), sign included (direction)
  std::int32_t zero_offset_counts = 0;  // encoder reading at position 0
  double min = 0, max = 0;              // position limits (SI)
  double max_velocity = 0;              // SI per second: the master never steps a target faster than this
  double following_error_window = 0;    // SI: the drive faults when actual lags target by more (0x6065)

  // SI → counts (rounded to nearest); throws CanError(bad_argument) outside the int32 range or non-finite.
  std::int32_t to_counts(double position) const;
  double to_si(std::int32_t counts) const {
    return (static_cast<double>(counts) - static_cast<double>(zero_offset_counts)) / counts_per_unit;
  }
  std::int32_t velocity_to_counts_per_s(double v) const;
};

struct BusConfig {
  std::chrono::microseconds sync_period{10'000};     // 100 Hz
  std::chrono::milliseconds heartbeat_period{20};    // producer time written to every drive (0x1017)
  std::chrono::milliseconds heartbeat_timeout{100};  // consumer: a drive silent this long is lost
  std::chrono::milliseconds boot_timeout{3'000};     // NMT reset → all boot-up messages
  std::chrono::milliseconds sdo_timeout{200};        // one expedited SDO round trip
  std::chrono::milliseconds enable_timeout{2'000};   // all drives to operation enabled
  std::vector<NodeConfig> nodes;

  // Index of the node named `name`, or -1.
  int find(const std::string& name) const;
  // Throws CanError(config) naming the first problem: duplicate names/ids, ids outside 1..127, zero counts per
  // unit, empty or inverted limits, limits beyond int32 counts, timing that cannot work (timeout ≤ period).
  void validate(const std::string& source) const;
};

// Parses YAML text (`source` names it in error messages); throws CanError(config).
BusConfig parse_bus_config(const std::string& yaml_text, const std::string& source = "<text>");
BusConfig load_bus_config(const std::string& path);
// The bundled Baxter configuration for "left" or "right" (installed share/grconv/can/ or the source tree's
// drivers/can/config/baxter_<limb>.yaml).
std::string default_bus_config_path(const std::string& limb = "left");

}  // namespace grconv::can
