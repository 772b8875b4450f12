#pragma once
// The arm on Baxter's DDS topics (the simulated arm, grconv-sim-baxter, or a bridge to a real one), behind
// RobotInterface. configure(limb) creates the endpoints of that limb:
//   reads   rt/robot/joint_states (JointState: every joint of the robot; the limb's seven picked by name, the
//           indices resolved once) and rt/robot/end_effector/<limb>_gripper/state (GripperState);
//   writes  rt/robot/limb/<limb>/joint_command (JointCommand, position mode) and …/<limb>_gripper/command.
// Joint states are used only when stamped newer than the newest one used (dds::NewerOnly): a duplicate or a
// replayed older sample is counted and dropped. A sample's time (ArmState::joints_ns, gripper_ns) is its
// source timestamp; commands carry write()'s now_ns as theirs (JointCommand has no header). The DDS arm never
// stops itself: read() is always true and fault() empty. With a robot namespace (topics::in_namespace) every
// topic moves under it (rt/<ns>/robot/...), so several arms share one domain.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::robot {

class DdsRobot final : public RobotInterface {
 public:
  // Keeps a reference to `participant`; it must outlive the robot. Throws grconv::Error for an invalid namespace.
  explicit DdsRobot(const dds::Participant& participant, std::string_view robot_namespace = {});

  void configure(kin::Limb limb) override;
  void activate() override;
  bool read(int64_t now_ns, ArmState& state) override;
  void write(const ArmCommand& command, int64_t now_ns) override;
  void deactivate() override;
  const char* name() const override { return "dds arm"; }
  const std::string& fault() const override { return fault_; }
  std::vector<std::string> drain_events() override;
  uint64_t joint_states_ignored() const override { return joint_order_.ignored(); }

  // Readers of the joint commands (the arm listening), for start-up checks and tests.
  uint32_t matched_readers() const;

 private:
  void take_joint_states();
  void take_gripper_states();

  const dds::Participant& participant_;
  std::string namespace_;
  std::unique_ptr<LimbJoints> limb_;
  std::unique_ptr<dds::Reader<msg::JointState>> joint_reader_;
  std::unique_ptr<dds::Reader<msg::GripperState>> gripper_reader_;
  std::unique_ptr<dds::Writer<msg::JointCommand>> joint_writer_;
  std::unique_ptr<dds::Writer<msg::GripperCommand>> gripper_writer_;
  dds::NewerOnly joint_order_;
  ArmState state_;
  // Received samples and outgoing commands, reused each period (names fixed at configure).
  msg::JointState joints_in_;
  msg::GripperState gripper_in_;
  dds::SampleInfo info_;
  msg::JointCommand joint_command_;
  msg::GripperCommand gripper_command_;
  void refuse(const char* what);  // logs a refused sample's reason once
  std::string why_, last_why_;    // why the last joint state was refused; logged once per new reason
  std::vector<std::string> events_;
  std::string fault_;  // stays empty
  bool active_ = false;
};

}  // namespace grconv::robot
