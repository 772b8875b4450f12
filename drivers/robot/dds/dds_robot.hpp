#pragma once
// The arm on Baxter's DDS topics (the simulated arm, grconv-sim-baxter, or a bridge to a real one), behind
// RobotInterface. configure(layout) creates the endpoints of the layout's limb (its `arm`, "left" or "right"):
//   reads   rt/robot/joint_states (JointState: every joint of the robot; the layout's joints picked by name, the
//           indices resolved once) and, where the layout claims the gripper,
//           rt/robot/end_effector/<limb>_gripper/state (GripperState);
//   writes  rt/robot/limb/<limb>/joint_command (JointCommand, position mode, the layout's joint names) and, with
//           the gripper, …/<limb>_gripper/command.
// One source per state topic (dds::WriterLock): the writer of the first joint state (gripper state) is held; a
// sample from a second live writer is never used and is a fault (read() false, fault() naming both writers): two
// sources of the arm's position mean the operator must look. A held writer that is gone (unmatched, liveliness
// lost: a restarted simulator or bridge) is replaced by the next one. Within the source, joint states are used
// only when stamped newer than the newest one used (dds::NewerOnly) and not further in the future of our wall
// clock than dds::kFutureStampTolerance; the rest are counted (joint_states_ignored) and each new reason is
// logged once. A sample's time (ArmState::joints_ns, gripper_ns) is its reception, on our CLOCK_MONOTONIC (the
// period's read() that took it); commands carry write()'s now_ns as theirs (JointCommand has no header). With a
// robot namespace (topics::in_namespace) every topic moves under it (rt/<ns>/robot/...), so several arms share
// one domain.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"
#include "drivers/dds/writer_lock.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::robot {

class DdsRobot final : public RobotInterface {
 public:
  // Keeps a reference to `participant`; it must outlive the robot. Throws grconv::Error for an invalid namespace.
  explicit DdsRobot(const dds::Participant& participant, std::string_view robot_namespace = {});

  // Throws grconv::Error for a layout check_layout() refuses or a limb other than "left" and "right".
  void configure(const JointLayout& layout) override;
  void activate() override;
  bool read(int64_t now_ns, ArmState& state) override;
  void write(const ArmCommand& command, int64_t now_ns) override;
  void deactivate() override;
  const char* name() const override { return "dds arm"; }
  const std::string& fault() const override { return fault_; }
  bool has_gripper() const override { return true; }  // the topics exist for each limb's gripper
  std::vector<std::string> drain_events() override;
  // Not newer than the newest used, stamped in the future, or from a second writer.
  uint64_t joint_states_ignored() const override { return joint_order_.ignored(); }

  // Readers of the joint commands (the arm listening), for start-up checks and tests.
  uint32_t matched_readers() const;

 private:
  void take_joint_states();
  void take_gripper_states();
  // The writer check of a valid sample: true when it may be used. A second live writer sets the fault.
  bool from_held_writer(dds::WriterLock& lock, const char* what);

  const dds::Participant& participant_;
  std::string namespace_;
  JointLayout layout_;
  std::unique_ptr<LimbJoints> limb_;
  std::unique_ptr<dds::Reader<msg::JointState>> joint_reader_;
  std::unique_ptr<dds::Reader<msg::GripperState>> gripper_reader_;
  std::unique_ptr<dds::Writer<msg::JointCommand>> joint_writer_;
  std::unique_ptr<dds::Writer<msg::GripperCommand>> gripper_writer_;
  std::unique_ptr<dds::WriterLock> joint_source_, gripper_source_;  // after the readers they watch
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
  std::string fault_;  // a second source of the arm's state; read() is false from then on
  bool active_ = false;
};

}  // namespace grconv::robot
