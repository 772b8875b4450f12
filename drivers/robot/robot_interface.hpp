#pragma once
// The arm as the controller sees it: one hardware interface with both directions, in the manner of
// ros2_control's SystemInterface. configure() takes the joint layout the controller claims (joint names, the
// gripper or not) and resolves the names once (the control loop never handles a string); activate() enables
// the arm; each control period read() reports the newest measured state and write() sends one command;
// deactivate() stops sending. DDS (Baxter's topics, the simulated arm), CAN (CiA 402 drives) and ROS 1 (a
// real Baxter through its SDK's topics) implement it, so the controller has no special case for any of them.
// Nothing here knows an arm's kinematics: the controller builds the layout from its own model and converts
// at its boundary. (C++17 as well as C++20: the ROS 1 arm's sources are C++17.)
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace grconv::robot {

// The most joints one arm may have: states and commands are fixed-size, so read() and write() never allocate.
inline constexpr std::size_t kMaxJoints = 16;

// What the controller claims at configure(), as ros2_control's hardware info names its interfaces: one
// position command interface and one position state interface per joint, and the gripper as an optional one.
struct JointLayout {
  // Where the transport addresses an arm by name: Baxter's limbs "left" and "right" (the DDS and ROS 1 topics
  // carry it); ignored where the bus itself says which joints there are (CAN).
  std::string arm;
  std::vector<std::string> joints;  // 1 … kMaxJoints distinct names, in the order of ArmState::q / ArmCommand::q
  bool gripper = false;             // the gripper interface is claimed: configure() fails where there is none
};

// One value per joint of the configured layout, in its order. Fixed capacity; the size is the layout's count.
class JointValues {
 public:
  JointValues() = default;
  // The first `n` of `values`; throws grconv::Error for more than kMaxJoints.
  JointValues(const double* values, std::size_t n);
  std::size_t size() const { return size_; }
  // Throws grconv::Error above kMaxJoints; new values are 0.
  void resize(std::size_t n);
  double& operator[](std::size_t i) { return values_[i]; }
  double operator[](std::size_t i) const { return values_[i]; }
  double* data() { return values_.data(); }
  const double* data() const { return values_.data(); }
  bool all_finite() const;
  // Same size and values.
  bool operator==(const JointValues& other) const;

 private:
  std::array<double, kMaxJoints> values_{};
  std::size_t size_ = 0;
};

// What read() reports. Ages are judged by the caller against its own CLOCK_MONOTONIC from the *_ns stamps, which
// are reception times on this host's CLOCK_MONOTONIC: never a sender's clock, so a peer whose clock is off cannot
// make stale state look fresh. (Senders' stamps order samples within one source, inside each implementation.)
struct ArmState {
  bool have_joints = false;     // a valid joint state has arrived since configure()
  JointValues q;                // rad, one per joint of the layout, in its order (sized by read() once configured)
  int64_t joints_ns = 0;        // CLOCK_MONOTONIC when the newest joint state was received (taken from the transport)
  bool have_gripper = false;    // only where the layout claimed the gripper
  double gripper_position = 0;  // Baxter's scale: 0 closed … 100 open
  bool gripper_moving = false;
  int64_t gripper_ns = 0;  // CLOCK_MONOTONIC when the newest gripper state was received
};

// What write() sends. Joints and gripper are separate: either may be absent in a period.
struct ArmCommand {
  bool send_joints = false;
  JointValues q;                    // rad, position set-points, one per joint of the layout
  bool send_gripper = false;        // only where the layout claimed the gripper
  double gripper_position = 100;    // 0 closed … 100 open
  double gripper_force = 0;         // N, where the gripper takes a force (0: its default)
  uint32_t gripper_command_id = 0;  // increments with each new gripper goal
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Claims the layout's interfaces. Throws grconv::Error naming what is missing (no such joint, no gripper
  // where the layout claims one, a layout check_layout() refuses, …). Measurements may arrive from here on;
  // commands only after activate().
  virtual void configure(const JointLayout& layout) = 0;
  // Enables the arm. read() reports have_joints only for joint states measured once the arm takes commands
  // (a robot that enables asynchronously reports none before): the controller commands nothing without
  // them, so its first command is the pose measured at enabling and no trajectory starts earlier.
  virtual void activate() = 0;
  // Fills `state` with the newest measurements; allocates nothing. Returns false when the arm has stopped
  // itself (e-stop, drive fault, safe stop, robot error): fault() then says why, and the controller must send
  // nothing more.
  virtual bool read(int64_t now_ns, ArmState& state) = 0;
  // Sends the command, stamped now_ns (CLOCK_REALTIME). Throws grconv::Error, with nothing sent, when not
  // active, after a fault, on a non-finite value, a set-point count other than the layout's, a gripper command
  // the layout did not claim, a gripper position outside 0 … 100 or outside a joint limit the hardware knows
  // (check_command() has the checks every arm shares). Allocates nothing.
  virtual void write(const ArmCommand& command, int64_t now_ns) = 0;
  // Stops commanding; safe to call after a fault (it then only records that the arm is inactive).
  virtual void deactivate() = 0;
  virtual const char* name() const = 0;
  // Why the arm stopped itself; empty while healthy.
  virtual const std::string& fault() const = 0;
  // The joints the hardware has, where it knows them before any state arrives (a CAN bus's drives, from its
  // configuration); empty where they are learnt from the states (DDS, ROS 1: one message names every joint of
  // the robot). The controller compares them with its kinematic model before configure().
  virtual std::vector<std::string> hardware_joints() const { return {}; }
  // Whether a gripper interface exists to claim (known before configure()).
  virtual bool has_gripper() const = 0;
  // Log lines the hardware produced since the last call (state changes, bus events, refused states); may
  // allocate while there is something to report, allocates nothing when there is not (the controller drains
  // every period).
  virtual std::vector<std::string> drain_events() { return {}; }
  // Joint states dropped because they were not newer than one already used from their source (a duplicate, a
  // replay), were stamped in the future, or came from a second source; 0 where the transport cannot deliver such
  // samples.
  virtual uint64_t joint_states_ignored() const { return 0; }
};

// The checks every configure() makes: 1 … kMaxJoints joints, each named, no name twice. Throws grconv::Error
// prefixed with `arm`.
void check_layout(const JointLayout& layout, const char* arm);

// The checks every write() makes before sending anything: as many set-points as the layout has joints, all
// finite; a gripper command only where the layout claimed the gripper, its position in 0 … 100 and its force
// finite and non-negative. Throws grconv::Error prefixed with `arm`; allocates nothing when it passes.
void check_command(const ArmCommand& command, const JointLayout& layout, const char* arm);

}  // namespace grconv::robot
