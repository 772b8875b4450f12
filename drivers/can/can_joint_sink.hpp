#pragma once
// JointCommandSink over CAN: each configured joint is a CiA 402 drive on the bus (node ids and unit conversion
// from the bus configuration), driven by Cia402Master. configure() brings the bus up (NMT, SDO) and resolves
// joint names to nodes once; activate() enables every drive; write() hands targets to the master's SYNC cycle;
// deactivate() disables the drives. A lost heartbeat, a drive fault or a dead bus puts the master in safe stop
// (every drive quick-stopped) and makes write() throw, so the controller stops too.
//
// Where the bus is (make_can_joint_sink's `where`, the part after "can:" in --joint-sink):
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
#include "drivers/robot/joint_sink.hpp"

namespace grconv::can {

class CanJointSink final : public robot::JointCommandSink {
 public:
  // Takes the transport; `sim` (optional) is the simulator process behind it, stopped after the master.
  CanJointSink(std::unique_ptr<CanTransport> transport, BusConfig config, std::unique_ptr<DriveSimProcess> sim = nullptr);
  ~CanJointSink() override;

  // Every name must be a node of the bus; nodes not named (e.g. the gripper) are held where they are, or
  // moved by write_gripper(). Throws grconv::Error (CanError) naming the problem.
  void configure(std::span<const std::string> joint_names) override;
  void activate() override;
  // Positions in the configured order, SI units. Refused (throws, nothing sent) when not active, in safe stop,
  // on a size mismatch, a non-finite value or a joint limit. `t_ns` is not used: CAN frames carry no time.
  void write(std::span<const double> positions, int64_t t_ns) override;
  void deactivate() override;
  const char* name() const override { return "can joint sink"; }

  // Actual positions of the configured joints (from the drives' TPDOs); false until every drive reported.
  bool read_positions(std::span<double> out) const;
  // The gripper node (the bus node named "<limb>_gripper"), on Baxter's scale: 0 closed … 100 open, mapped
  // linearly onto the node's [min, max]. Throws if the bus has no gripper node.
  bool has_gripper() const { return gripper_index_ >= 0; }
  void write_gripper(double percent_open);
  double read_gripper() const;

  Cia402Master& master() { return *master_; }
  DriveSimProcess* simulator() { return sim_.get(); }  // for "sim": fault injection and statistics
  const BusConfig& bus_config() const { return master_->config(); }

 private:
  std::unique_ptr<DriveSimProcess> sim_;       // destroyed last
  std::unique_ptr<CanTransport> transport_;
  std::unique_ptr<Cia402Master> master_;
  std::vector<int> node_of_joint_;             // configured joint → bus node index
  std::vector<double> targets_;                // one per bus node, SI
  mutable std::vector<double> positions_;      // scratch for read_positions
  int gripper_index_ = -1;
  bool configured_ = false, active_ = false;
};

// Builds the sink for `where` (see above) with the bus configuration at `config_path` (empty: the bundled
// Baxter configuration of `limb`). Throws CanError naming what is wrong (unsupported kernel, no interface, …).
std::unique_ptr<CanJointSink> make_can_joint_sink(const std::string& where, const std::string& config_path = {},
                                                  const std::string& limb = "left");

}  // namespace grconv::can
