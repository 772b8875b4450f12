#include "grconv-controller/make_robot.hpp"

#include "drivers/can/can_robot.hpp"
#include "drivers/dds/dds_robot.hpp"
#include "model/core/error.hpp"

namespace grconv::controller {

std::unique_ptr<robot::RobotInterface> make_robot(const std::string& spec, const dds::Participant& participant,
                                                  const RobotOptions& options) {
  if (spec == "dds") return std::make_unique<robot::DdsRobot>(participant);
  if (spec.starts_with("can:")) return can::make_can_robot(spec.substr(4), options.can_config, options.limb);
  throw Error("--joint-sink '" + spec + "': expected dds, can:IFACE, can:sim or can:unix:ADDR");
}

}  // namespace grconv::controller
