#pragma once
// The ROS 1 side of the simulated Baxter (grconv-sim-baxter --ros1): the SDK's topics as the robot serves
// them. Joint states carry the robot's 17 joints in alphabetical order (head, both arms, torso); /robot/state
// says enabled / stopped; each gripper reports its id. The rules the robot applies to what it receives live
// here too: joint commands are ignored while disabled or e-stopped, gripper commands with another id always.
// The physics stays in the simulator's loop, which calls take() and publish() from one thread.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::ros1 {

struct SimJointCommand {
  bool have = false;
  std::array<bool, kin::kArmDof> named{};  // joints the newest command set
  kin::JointVector target = kin::JointVector::Zero();
};
struct SimGripperCommand {
  enum Kind { none, go, stop, calibrate } kind = none;
  double position = 100;
};
struct SimLimbState {
  kin::JointVector q = kin::JointVector::Zero(), qd = kin::JointVector::Zero();
  double gripper_position = 100;
  bool gripper_moving = false;
};
struct SimCounters {
  uint64_t joint_commands = 0, ignored_while_disabled = 0, rejected = 0, gripper_wrong_id = 0;
};

class SimBaxterNode {
 public:
  // Starts roscpp (ROS_MASTER_URI, ROS_IP) and serves the topics; the grippers report these ids. The robot
  // reports enabled `enable_delay_s` after the first request to enable (a robot slow to enable).
  SimBaxterNode(uint32_t left_gripper_id, uint32_t right_gripper_id, bool start_calibrated, double enable_delay_s = 0);
  ~SimBaxterNode();
  SimBaxterNode(const SimBaxterNode&) = delete;
  SimBaxterNode& operator=(const SimBaxterNode&) = delete;

  // The newest joint command and the gripper commands' net effect since the last call, for one limb.
  void take(kin::Limb limb, SimJointCommand& joints, SimGripperCommand& gripper);
  // Every joint command applied since the last call, in arrival order (the full target each set), for the
  // record.
  void take_commands(kin::Limb limb, std::vector<kin::JointVector>& commands);
  // Publishes joint states (unless paused), both gripper states and the robot state.
  void publish(const std::array<SimLimbState, 2>& limbs, int64_t wall_ns);
  void press_estop();                    // as the red button: stopped, disabled, until restarted
  void pause_joint_states(bool paused);  // a robot whose joint states stop (tests of the watchdog)
  bool enabled() const;
  SimCounters counters() const;
  std::vector<std::string> drain_events();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grconv::ros1
