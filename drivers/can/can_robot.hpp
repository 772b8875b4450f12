#pragma once
// The arm on CiA 402 drives over CAN, behind RobotInterface: each joint of the limb is a drive on the bus (node
// ids and unit conversion from the bus configuration), driven by Cia402Master. configure() brings the bus up
// (NMT, SDO) and resolves the layout's joint names to nodes once; activate() enables every drive; read() reports
// the drives' actual positions (TPDO each SYNC) and the gripper node; write() hands targets to the master's
// SYNC cycle; deactivate() disables the drives. Any number of joints fits (up to robot::kMaxJoints): the bus
// configuration says which drives there are, the layout which of them the controller commands. A lost heartbeat, a
// drive fault or a dead bus puts the master in safe stop (every drive quick-stopped): read() then returns false,
// fault() says why, and write() throws.
//
// Where the bus is (make_can_robot's `where`, the part after "can:" in --joint-sink):
//   IFACE         a SocketCAN interface: can0, vcan0 …
//   sim           simulated drives in a child process (grconv-can-drive-sim) over a seqpacket socketpair
//   unix:ADDR     a grconv-can-drive-sim already listening at ADDR (a path or @abstract-name)
#include <memory>
#include <string>
#include <vector>

#include "drivers/can/bus_config.hpp"
#include "drivers/can/cia402_master.hpp"
#include "drivers/can/drive_sim_process.hpp"
#include "drivers/can/transport.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::can {

class CanRobot final : public robot::RobotInterface {
 public:
  // Takes the transport; `sim` (optional) is the simulator process behind it, stopped after the master.
  CanRobot(std::unique_ptr<CanTransport> transport, BusConfig config, std::unique_ptr<DriveSimProcess> sim = nullptr);
  ~CanRobot() override;

  // Every joint of the layout must be a node of the bus, and a claimed gripper its "*_gripper" node; nodes not
  // named are held where they are (the gripper, when not claimed). The layout's `arm` is not used. Throws
  // grconv::Error (CanError) naming the problem.
  void configure(const robot::JointLayout& layout) override;
  void activate() override;
  // Joints once every drive has reported, stamped with this read's CLOCK_MONOTONIC (CAN frames carry no time; the
  // master's heartbeat supervision bounds how old a drive's report can be, a silent drive is a safe stop, and
  // one configuration node per node id means one source per joint); `now_ns` is not used. The gripper node (the bus
  // node named "*_gripper") on Baxter's scale, 0 closed … 100 open, mapped linearly onto the node's
  // [min, max], moving while more than 1 away from its goal. False in safe stop.
  bool read(int64_t now_ns, robot::ArmState& state) override;
  // Refused (throws, nothing sent) when not active, in safe stop, on a non-finite value, a joint limit, or a
  // gripper command the layout did not claim. `now_ns` is not used.
  void write(const robot::ArmCommand& command, int64_t now_ns) override;
  void deactivate() override;
  const char* name() const override { return "can arm"; }
  const std::string& fault() const override { return fault_; }
  std::vector<std::string> drain_events() override { return master_->drain_events(); }

  // The bus's nodes but the gripper, in the configuration's order.
  std::vector<std::string> hardware_joints() const override;
  bool has_gripper() const override { return gripper_index_ >= 0; }
  Cia402Master& master() { return *master_; }
  DriveSimProcess* simulator() { return sim_.get(); }  // for "sim": fault injection and statistics
  const BusConfig& bus_config() const { return master_->config(); }

 private:
  double gripper_percent(double position) const;

  std::unique_ptr<DriveSimProcess> sim_;  // destroyed last
  std::unique_ptr<CanTransport> transport_;
  std::unique_ptr<Cia402Master> master_;
  robot::JointLayout layout_;
  std::vector<int> node_of_joint_;  // joint of the layout → bus node index
  std::vector<double> targets_;     // one per bus node, SI
  std::vector<double> positions_;   // one per bus node, SI: read()'s scratch
  int gripper_index_ = -1;
  double gripper_goal_ = 100;  // last commanded, 0 … 100
  std::string fault_;
  bool configured_ = false, active_ = false;
};

// Builds the arm for `where` (see above) with the bus configuration at `config_path` (empty: the bundled Baxter
// configuration of the limb `baxter_limb`, "left" or "right"). Throws CanError naming what is wrong (unsupported
// kernel, no interface, …).
std::unique_ptr<CanRobot> make_can_robot(const std::string& where, const std::string& config_path = {},
                                         const std::string& baxter_limb = "left");

}  // namespace grconv::can
