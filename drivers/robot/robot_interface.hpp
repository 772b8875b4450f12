#pragma once
// The arm as the controller sees it: one hardware interface with both directions, in the manner of
// ros2_control's SystemInterface. configure() resolves the limb's joint names once (the control loop never
// handles a string); activate() enables the arm; each control period read() reports the newest measured state
// and write() sends one command; deactivate() stops sending. DDS (Baxter's topics, the simulated arm),
// CAN (CiA 402 drives) and ROS 1 (a real Baxter through its SDK's topics) implement it, so the controller has
// no special case for any of them.
#include <cstdint>
#include <string>
#include <vector>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::robot {

// What read() reports. Ages are judged by the caller against its own CLOCK_MONOTONIC from the *_ns stamps, which
// are reception times on this host's CLOCK_MONOTONIC: never a sender's clock, so a peer whose clock is off cannot
// make stale state look fresh. (Senders' stamps order samples within one source, inside each implementation.)
struct ArmState {
  bool have_joints = false;                       // a valid joint state has arrived since configure()
  kin::JointVector q = kin::JointVector::Zero();  // rad, the limb's seven joints, s0 … w2 (limb_joint_names)
  int64_t joints_ns = 0;  // CLOCK_MONOTONIC when the newest joint state was received (taken from the transport)
  bool have_gripper = false;
  double gripper_position = 0;  // Baxter's scale: 0 closed … 100 open
  bool gripper_moving = false;
  int64_t gripper_ns = 0;  // CLOCK_MONOTONIC when the newest gripper state was received
};

// What write() sends. Joints and gripper are separate: either may be absent in a period.
struct ArmCommand {
  bool send_joints = false;
  kin::JointVector q = kin::JointVector::Zero();  // rad, position set-points, s0 … w2
  bool send_gripper = false;
  double gripper_position = 100;    // 0 closed … 100 open
  double gripper_force = 0;         // N, where the gripper takes a force (0: its default)
  uint32_t gripper_command_id = 0;  // increments with each new gripper goal
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Throws grconv::Error naming what is missing (no such joint, no gripper where one is required, …).
  // Measurements may arrive from here on; commands only after activate().
  virtual void configure(kin::Limb limb) = 0;
  // Enables the arm. read() reports have_joints only for joint states measured once the arm takes commands
  // (a robot that enables asynchronously reports none before): the controller commands nothing without
  // them, so its first command is the pose measured at enabling and no trajectory starts earlier.
  virtual void activate() = 0;
  // Fills `state` with the newest measurements; allocates nothing. Returns false when the arm has stopped
  // itself (e-stop, drive fault, safe stop, robot error): fault() then says why, and the controller must send
  // nothing more.
  virtual bool read(int64_t now_ns, ArmState& state) = 0;
  // Sends the command, stamped now_ns (CLOCK_REALTIME). Throws grconv::Error, with nothing sent, when not
  // active, after a fault, on a non-finite value, a gripper position outside 0 … 100 or outside a joint limit
  // the hardware knows (check_command() has the checks every arm shares). Allocates nothing.
  virtual void write(const ArmCommand& command, int64_t now_ns) = 0;
  // Stops commanding; safe to call after a fault (it then only records that the arm is inactive).
  virtual void deactivate() = 0;
  virtual const char* name() const = 0;
  // Why the arm stopped itself; empty while healthy.
  virtual const std::string& fault() const = 0;
  // Log lines the hardware produced since the last call (state changes, bus events, refused states); may
  // allocate while there is something to report, allocates nothing when there is not (the controller drains
  // every period).
  virtual std::vector<std::string> drain_events() { return {}; }
  // Joint states dropped because they were not newer than one already used from their source (a duplicate, a
  // replay), were stamped in the future, or came from a second source; 0 where the transport cannot deliver such
  // samples.
  virtual uint64_t joint_states_ignored() const { return 0; }
};

// The checks every write() makes before sending anything: finite set-points, a gripper position in 0 … 100
// and a finite, non-negative force. Throws grconv::Error prefixed with `arm`; allocates nothing when it passes.
void check_command(const ArmCommand& command, const char* arm);

}  // namespace grconv::robot
