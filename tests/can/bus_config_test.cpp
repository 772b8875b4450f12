#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "can_test_support.hpp"
#include "drivers/can/bus_config.hpp"
#include "drivers/can/can_error.hpp"

namespace grconv::can {
namespace {

TEST(CanBusConfig, BundledConfigHasOneNodePerBaxterJointPlusGripper) {
  const BusConfig cfg = load_bus_config(testing::bundled_config());
  const char* names[] = {"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2", "left_gripper"};
  ASSERT_EQ(cfg.nodes.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(cfg.nodes[static_cast<std::size_t>(i)].name, names[i]);
    EXPECT_EQ(cfg.find(names[i]), i);
  }
  EXPECT_EQ(cfg.sync_period, std::chrono::milliseconds(10));
  const NodeConfig& e1 = cfg.nodes[3];
  EXPECT_DOUBLE_EQ(e1.min, -0.05);
  EXPECT_DOUBLE_EQ(e1.max, 2.618);
  EXPECT_LT(e1.counts_per_unit, 0) << "direction -1 flips the sign";
  EXPECT_EQ(cfg.nodes[7].unit, "m");
}

TEST(CanBusConfig, UnitConversionRoundTripsWithinHalfACount) {
  const BusConfig cfg = load_bus_config(testing::bundled_config());
  const NodeConfig& s0 = cfg.nodes[0];
  EXPECT_NEAR(s0.counts_per_unit, 131072.0 * 100 / (2 * std::numbers::pi), 1e-6);
  EXPECT_EQ(s0.to_counts(0.0), 0);
  EXPECT_EQ(s0.to_counts(2 * std::numbers::pi / 100), 131072);  // one motor revolution
  const NodeConfig& w2 = cfg.nodes[6];
  EXPECT_EQ(w2.to_counts(0.0), 1000) << "zero offset";
  EXPECT_DOUBLE_EQ(w2.to_si(1000), 0.0);
  for (const NodeConfig& n : cfg.nodes) {
    for (double x = n.min; x <= n.max; x += (n.max - n.min) / 97) {
      const double back = n.to_si(n.to_counts(x));
      EXPECT_LE(std::abs(back - x), 0.5 / std::abs(n.counts_per_unit) + 1e-12) << n.name << " at " << x;
    }
  }
  EXPECT_EQ(cfg.nodes[7].to_counts(0.05), 50000);
  EXPECT_THROW(s0.to_counts(1e9), CanError);
  EXPECT_THROW(s0.to_counts(NAN), CanError);
}

void expect_config_error(const std::string& yaml, const std::string& needle) {
  try {
    parse_bus_config(yaml, "test.yaml");
    ADD_FAILURE() << "accepted:\n" << yaml;
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::config);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
}

const std::string kNode = "{name: j, node_id: 1, encoder_counts_per_rev: 4096, min: -1, max: 1, max_velocity: 1}";

TEST(CanBusConfig, RejectsBadConfigurations) {
  expect_config_error("nodes: [" + kNode + ", " + kNode + "]", "duplicate node name");
  expect_config_error("nodes: [" + kNode +
                          ", {name: k, node_id: 1, encoder_counts_per_rev: 4096, min: -1, max: 1, max_velocity: 1}]",
                      "duplicate node_id");
  expect_config_error("nodes: [{name: j, node_id: 0, encoder_counts_per_rev: 1, min: -1, max: 1, max_velocity: 1}]",
                      "node_id must be 1..127");
  expect_config_error("nodes: [{name: j, node_id: 1, min: -1, max: 1, max_velocity: 1}]", "encoder_counts_per_rev");
  expect_config_error("nodes: [{name: j, node_id: 1, encoder_counts_per_rev: 4096, min: 1, max: -1, max_velocity: 1}]",
                      "min < max");
  expect_config_error("nodes: [{name: j, node_id: 1, unit: deg, counts_per_unit: 5, min: -1, max: 1, max_velocity: 1}]",
                      "unit");
  expect_config_error("nodes: [{name: g, node_id: 1, unit: m, min: 0, max: 1, max_velocity: 1}]", "counts_per_unit");
  expect_config_error("nodes: [{name: j, node_id: 1, counts_per_unit: 1e9, min: -10, max: 10, max_velocity: 1}]",
                      "32-bit");
  expect_config_error("bus: {heartbeat_period_ms: 50, heartbeat_timeout_ms: 40}\nnodes: [" + kNode + "]",
                      "heartbeat_timeout_ms");
  expect_config_error("bus: {sync_period_ms: abc}\nnodes: [" + kNode + "]", "wrong type");
  expect_config_error("nodes: []", "no nodes");
  expect_config_error("nodes: [1, 2", "YAML");
  expect_config_error("just a string", "mapping");
  EXPECT_THROW(load_bus_config("/nonexistent/bus.yaml"), CanError);
}

TEST(CanBusConfig, AcceptsAMinimalConfiguration) {
  const BusConfig cfg = parse_bus_config("nodes: [" + kNode + "]");
  ASSERT_EQ(cfg.nodes.size(), 1u);
  EXPECT_EQ(cfg.heartbeat_timeout, std::chrono::milliseconds(100));
  EXPECT_NEAR(cfg.nodes[0].following_error_window, 0.4, 1e-12) << "default: a fifth of the range";
}

}  // namespace
}  // namespace grconv::can
