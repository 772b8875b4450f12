#pragma once
// grconv-sim-baxter's options, shared by its DDS loop (main.cpp) and its ROS 1 loop (ros1_sim.cpp): both run
// the same joint dynamics and grippers (calib/kinematics/joint_dynamics.hpp) with the same parameters.
#include <cstdint>
#include <string>

#include "calib/kinematics/baxter.hpp"

namespace grconv::sim {

struct Options {
  double rate_hz = 100, tau_s = 0.05, gripper_rate = 200, duration_s = 0, hand_to_tip_m = kin::kElectricGripperTip;
  std::string record;
  std::string robot_namespace;  // --namespace: every DDS topic under rt/<ns>/robot/...
  int domain = -1;
  bool verbose = false;
  bool ros1 = false;
  uint32_t gripper_id = 65538;  // what the ROS 1 grippers report as their id
  double enable_delay_s = 0;    // ROS 1: from the first enable request to reporting enabled
};

// ROS 1: the Baxter SDK's topics on the master at ROS_MASTER_URI (drivers/ros1/sim_baxter_node.hpp), until
// SIGINT/SIGTERM (common/stop_signal.hpp) or --duration.
int run_ros1(const Options& o);

}  // namespace grconv::sim
