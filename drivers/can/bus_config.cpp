#include "drivers/can/bus_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "drivers/can/can_error.hpp"
#include "model/base/paths.hpp"

namespace grconv::can {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw CanError(CanErrorKind::config, source + ": " + what);
}

template <typename T>
T get(const YAML::Node& node, const char* key, const std::string& where, const std::string& source) {
  const YAML::Node v = node[key];
  if (!v) fail(source, where + ": missing '" + key + "'");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    fail(source, where + ": '" + key + "' has the wrong type");
  }
}

template <typename T>
T get_or(const YAML::Node& node, const char* key, T fallback, const std::string& where, const std::string& source) {
  if (!node[key]) return fallback;
  return get<T>(node, key, where, source);
}

}  // namespace

std::int32_t NodeConfig::to_counts(double position) const {
  const double c = static_cast<double>(zero_offset_counts) + position * counts_per_unit;
  if (!std::isfinite(c) || c > std::numeric_limits<std::int32_t>::max() || c < std::numeric_limits<std::int32_t>::min())
    throw CanError(CanErrorKind::bad_argument,
                   name + ": position " + std::to_string(position) + " " + unit + " is outside the encoder's range");
  return static_cast<std::int32_t>(std::lround(c));
}

std::int32_t NodeConfig::velocity_to_counts_per_s(double v) const {
  const double c = std::abs(v * counts_per_unit);
  if (!std::isfinite(c) || c > std::numeric_limits<std::int32_t>::max())
    throw CanError(CanErrorKind::bad_argument, name + ": velocity outside the encoder's range");
  return static_cast<std::int32_t>(std::lround(c));
}

int BusConfig::find(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

void BusConfig::validate(const std::string& source) const {
  if (nodes.empty()) fail(source, "no nodes");
  if (sync_period < std::chrono::milliseconds(1) || sync_period > std::chrono::seconds(1))
    fail(source, "sync_period_ms must be 1..1000");
  if (heartbeat_period.count() < 1 || heartbeat_period.count() > 65535)
    fail(source, "heartbeat_period_ms must be 1..65535 (it is written to 0x1017, u16 ms)");
  if (heartbeat_timeout <= heartbeat_period || heartbeat_timeout <= sync_period)
    fail(source, "heartbeat_timeout_ms must exceed both heartbeat_period_ms and the SYNC period");
  if (boot_timeout.count() <= 0 || sdo_timeout.count() <= 0 || enable_timeout.count() <= 0)
    fail(source, "boot/sdo/enable timeouts must be positive");
  std::set<std::string> names;
  std::set<int> ids;
  for (const NodeConfig& n : nodes) {
    const std::string where = "node '" + n.name + "'";
    if (n.name.empty()) fail(source, "a node without a name");
    if (!names.insert(n.name).second) fail(source, "duplicate node name '" + n.name + "'");
    if (n.node_id < 1 || n.node_id > 127) fail(source, where + ": node_id must be 1..127");
    if (!ids.insert(n.node_id).second) fail(source, where + ": duplicate node_id " + std::to_string(n.node_id));
    if (n.unit != "rad" && n.unit != "m") fail(source, where + ": unit must be 'rad' or 'm'");
    if (!std::isfinite(n.counts_per_unit) || std::abs(n.counts_per_unit) < 1e-9)
      fail(source, where + ": counts per unit must be finite and non-zero");
    if (!std::isfinite(n.min) || !std::isfinite(n.max) || !(n.min < n.max)) fail(source, where + ": needs min < max");
    if (!(n.max_velocity > 0) || !std::isfinite(n.max_velocity)) fail(source, where + ": max_velocity must be > 0");
    if (!(n.following_error_window > 0) || !std::isfinite(n.following_error_window))
      fail(source, where + ": following_error_window must be > 0");
    try {
      (void)n.to_counts(n.min);
      (void)n.to_counts(n.max);
      (void)n.velocity_to_counts_per_s(n.max_velocity);
      (void)n.velocity_to_counts_per_s(n.following_error_window);
    } catch (const CanError&) {
      fail(source, where + ": limits do not fit 32-bit encoder counts");
    }
  }
}

BusConfig parse_bus_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    fail(source, std::string("YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source, "top level must be a mapping with 'bus' and 'nodes'");
  BusConfig cfg;
  const YAML::Node bus = root["bus"];
  if (bus) {
    if (!bus.IsMap()) fail(source, "'bus' must be a mapping");
    cfg.sync_period = std::chrono::microseconds(
        std::llround(1000.0 * get_or<double>(bus, "sync_period_ms", 10.0, "bus", source)));
    cfg.heartbeat_period = std::chrono::milliseconds(get_or<int>(bus, "heartbeat_period_ms", 20, "bus", source));
    cfg.heartbeat_timeout = std::chrono::milliseconds(get_or<int>(bus, "heartbeat_timeout_ms", 100, "bus", source));
    cfg.boot_timeout = std::chrono::milliseconds(get_or<int>(bus, "boot_timeout_ms", 3000, "bus", source));
    cfg.sdo_timeout = std::chrono::milliseconds(get_or<int>(bus, "sdo_timeout_ms", 200, "bus", source));
    cfg.enable_timeout = std::chrono::milliseconds(get_or<int>(bus, "enable_timeout_ms", 2000, "bus", source));
  }
  const YAML::Node nodes = root["nodes"];
  if (!nodes || !nodes.IsSequence()) fail(source, "'nodes' must be a list");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const YAML::Node n = nodes[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    if (!n.IsMap()) fail(source, where + " must be a mapping");
    NodeConfig node;
    node.name = get<std::string>(n, "name", where, source);
    const int id = get<int>(n, "node_id", where, source);
    if (id < 1 || id > 127) fail(source, where + " ('" + node.name + "'): node_id must be 1..127");
    node.node_id = static_cast<std::uint8_t>(id);
    node.unit = get_or<std::string>(n, "unit", "rad", where, source);
    const double direction = get_or<double>(n, "direction", 1.0, where, source);
    if (direction != 1.0 && direction != -1.0) fail(source, where + ": direction must be 1 or -1");
    if (n["counts_per_unit"]) {
      if (n["encoder_counts_per_rev"] || n["gear_ratio"])
        fail(source, where + ": give counts_per_unit or encoder_counts_per_rev + gear_ratio, not both");
      node.counts_per_unit = direction * get<double>(n, "counts_per_unit", where, source);
    } else {
      if (node.unit != "rad") fail(source, where + ": a linear axis needs counts_per_unit");
      const double cpr = get<double>(n, "encoder_counts_per_rev", where, source);
      const double gear = get_or<double>(n, "gear_ratio", 1.0, where, source);
      node.counts_per_unit = direction * cpr * gear / (2.0 * std::numbers::pi);
    }
    const std::int64_t zero = get_or<std::int64_t>(n, "zero_offset_counts", 0, where, source);
    if (zero > std::numeric_limits<std::int32_t>::max() || zero < std::numeric_limits<std::int32_t>::min())
      fail(source, where + ": zero_offset_counts outside int32");
    node.zero_offset_counts = static_cast<std::int32_t>(zero);
    node.min = get<double>(n, "min", where, source);
    node.max = get<double>(n, "max", where, source);
    node.max_velocity = get<double>(n, "max_velocity", where, source);
    node.following_error_window = get_or<double>(n, "following_error_window", 0.2 * (node.max - node.min), where,
                                                 source);
    cfg.nodes.push_back(std::move(node));
  }
  cfg.validate(source);
  return cfg;
}

BusConfig load_bus_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CanError(CanErrorKind::config, "cannot open CAN bus configuration '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_bus_config(ss.str(), path);
}

std::string default_bus_config_path(const std::string& limb) {
  namespace fs = std::filesystem;
  if (limb != "left" && limb != "right")
    throw CanError(CanErrorKind::bad_argument, "limb must be 'left' or 'right', not '" + limb + "'");
  const std::string file = "baxter_" + limb + ".yaml";
  const fs::path dir = grconv::data_dir();
  std::error_code ec;
  if (fs::exists(dir / "can" / file, ec)) return (dir / "can" / file).string();
  return (dir / "drivers" / "can" / "config" / file).string();
}

}  // namespace grconv::can
