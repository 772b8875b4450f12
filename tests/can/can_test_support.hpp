#pragma once
// Paths and helpers shared by the CAN tests.
#include <nlohmann/json.hpp>

#include <string>

#include "drivers/can/drive_sim_process.hpp"

namespace grconv::can::testing {

inline std::string bundled_config() { return std::string(GRCONV_SOURCE_DIR) + "/drivers/can/config/baxter_left.yaml"; }
inline std::string drive_sim_program() { return std::string(GRCONV_BIN_DIR) + "/grconv-can-drive-sim"; }

inline nlohmann::json sim_query(DriveSimProcess& sim, const std::string& line) {
  return nlohmann::json::parse(sim.query(line));
}

}  // namespace grconv::can::testing
