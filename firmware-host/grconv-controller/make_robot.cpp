#include "grconv-controller/make_robot.hpp"

#include "drivers/can/can_robot.hpp"
#include "drivers/robot/dds/dds_robot.hpp"
#include "model/base/error.hpp"
#ifdef GRCONV_WITH_ROS1
#include "drivers/ros1/ros1_baxter.hpp"
#endif

namespace grconv::controller {

std::unique_ptr<robot::RobotInterface> make_robot(const std::string& spec, const dds::Participant& participant,
                                                  const RobotOptions& options) {
  if (spec == "dds") return std::make_unique<robot::DdsRobot>(participant, options.robot_namespace);
  if (!options.robot_namespace.empty())
    throw Error("--robot-namespace applies to --joint-sink dds only (not '" + spec + "')");
  if (spec == "ros1") {
#ifdef GRCONV_WITH_ROS1
    return std::make_unique<ros1::Ros1Baxter>();
#else
    throw Error("--joint-sink ros1: this build has no ROS 1 support (GRCONV_WITH_ROS1=OFF)");
#endif
  }
  if (spec.starts_with("can:"))
    return can::make_can_robot(spec.substr(4), options.can_config, std::string(kin::limb_name(options.limb)));
  throw Error("--joint-sink '" + spec + "': expected dds, can:IFACE, can:sim, can:unix:ADDR or ros1");
}

}  // namespace grconv::controller
