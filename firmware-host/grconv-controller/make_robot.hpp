#pragma once
// The arm the controller drives, chosen by --joint-sink: the loop then sees only robot::RobotInterface.
//   dds            Baxter's topics over DDS (the simulated arm, grconv-sim-baxter): DdsRobot
//   ros1           a real Baxter through its SDK's ROS 1 topics, master at $ROS_MASTER_URI
//   (drivers/ros1/ros1_baxter.hpp) can:WHERE      CiA 402 drives on a CAN bus (WHERE: IFACE, sim or unix:ADDR;
//   drivers/can/can_robot.hpp)
#include <memory>
#include <string>

#include "calib/kinematics/arm_model.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::controller {

struct RobotOptions {
  kin::Limb limb = kin::Limb::left;  // picks a CAN bus's default configuration
  std::string can_config;            // --can-config: bus configuration file (empty: the bundled one of the limb)
  std::string robot_namespace = {};  // --robot-namespace: the DDS arm's topics under rt/<ns>/robot/...
};

// Builds (not yet configured) the arm for `joint_sink_spec`; `participant` must outlive it. Throws grconv::Error
// naming the accepted forms for an unknown spec, or what the transport lacks.
std::unique_ptr<robot::RobotInterface> make_robot(const std::string& joint_sink_spec,
                                                  const dds::Participant& participant, const RobotOptions& options);

}  // namespace grconv::controller
