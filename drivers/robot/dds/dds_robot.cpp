#include "drivers/robot/dds/dds_robot.hpp"

#include <cstdio>

#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"
#include "model/base/error.hpp"

namespace grconv::robot {

DdsRobot::DdsRobot(const dds::Participant& participant, std::string_view robot_namespace)
    : participant_(participant), namespace_(topics::normalize_namespace(robot_namespace)) {}

void DdsRobot::configure(const JointLayout& layout) {
  if (active_) throw Error("dds arm: configure while active");
  check_layout(layout, name());
  if (layout.arm != "left" && layout.arm != "right")
    throw Error("dds arm: limb '" + layout.arm + "': Baxter's topics are those of the limbs 'left' and 'right'");
  const bool left = layout.arm == "left";
  layout_ = layout;
  limb_ = std::make_unique<LimbJoints>(layout.joints);
  const auto topic = [&](const char* name) { return topics::in_namespace(namespace_, name); };
  joint_reader_ = std::make_unique<dds::Reader<msg::JointState>>(participant_, topic(topics::kJointStates),
                                                                 topics::kStateQos);
  joint_writer_ = std::make_unique<dds::Writer<msg::JointCommand>>(
      participant_, topic(left ? topics::kLeftJointCommand : topics::kRightJointCommand), topics::kCommandQos);
  joint_source_ = std::make_unique<dds::WriterLock>(joint_reader_->entity());
  gripper_source_.reset();  // before the reader it watches
  gripper_reader_.reset();
  gripper_writer_.reset();
  if (layout.gripper) {
    gripper_reader_ = std::make_unique<dds::Reader<msg::GripperState>>(
        participant_, topic(left ? topics::kLeftGripperState : topics::kRightGripperState), topics::kStateQos);
    gripper_writer_ = std::make_unique<dds::Writer<msg::GripperCommand>>(
        participant_, topic(left ? topics::kLeftGripperCommand : topics::kRightGripperCommand), topics::kCommandQos);
    gripper_source_ = std::make_unique<dds::WriterLock>(gripper_reader_->entity());
  }
  joint_command_.mode = msg::JointCommand::position;
  joint_command_.names = limb_->names();
  joint_command_.command.assign(joint_command_.names.size(), 0.0);
  gripper_command_.gripper = layout.arm + "_gripper";
  gripper_command_.command = msg::GripperCommand::go;
  state_ = ArmState{};
  state_.q.resize(layout.joints.size());
  joint_order_ = dds::NewerOnly{};
  fault_.clear();
}

void DdsRobot::activate() {
  if (!limb_) throw Error("dds arm: activate before configure");
  active_ = true;
}

bool DdsRobot::from_held_writer(dds::WriterLock& lock, const char* what) {
  const uint64_t held = lock.held();
  switch (lock.admit(info_.publication_handle)) {
    case dds::WriterLock::Verdict::first:
    case dds::WriterLock::Verdict::same: return true;
    case dds::WriterLock::Verdict::replaced:
      events_.push_back(std::string(what) + "s: " + lock.describe(lock.held()) + " replaces " + lock.describe(held) +
                        ", which is gone");
      if (&lock == joint_source_.get()) joint_order_.new_source();
      return true;
    case dds::WriterLock::Verdict::other: break;
  }
  if (fault_.empty()) {  // once: the first sample of the second source names both
    fault_ = std::string(what) + "s from a second live " + lock.describe(info_.publication_handle) + " while " +
             lock.describe(held) + " publishes them: two sources of the arm's state";
    events_.push_back(fault_);
  }
  return false;
}

void DdsRobot::take_joint_states() {
  // Keep-last 1 queues: drain in case more than one arrived since the last period; the newest valid one wins.
  while (joint_reader_->try_take(joints_in_, &info_)) {
    if (!msg::valid(joints_in_, &why_)) {  // a sample from another process: every field checked before use
      refuse("joint state");
      continue;
    }
    if (!from_held_writer(*joint_source_, "joint state")) {
      joint_order_.count_ignored();
      continue;
    }
    const int64_t stamp = joints_in_.header.stamp.to_ns();
    if (dds::stamped_in_future(stamp, info_.reception_ns)) {
      joint_order_.count_ignored();
      char buf[96];
      std::snprintf(buf, sizeof buf, "stamped %.3f s ahead of this host's clock",
                    static_cast<double>(stamp - info_.reception_ns) * 1e-9);
      why_ = buf;
      refuse("joint state");
      continue;
    }
    if (!joint_order_.newer(stamp)) {
      joint_order_.count_ignored();
      continue;
    }
    if (limb_->extract(joints_in_.name, joints_in_.position, state_.q, &why_)) {
      joint_order_.accept(stamp);
      state_.joints_ns = info_.received_mono_ns;
      state_.have_joints = true;
    } else {
      refuse("joint state");
    }
  }
}

void DdsRobot::refuse(const char* what) {
  if (why_ == last_why_) return;  // each new reason is logged once
  events_.push_back(std::string("ignoring ") + what + ": " + why_);
  last_why_ = why_;
}

void DdsRobot::take_gripper_states() {
  while (gripper_reader_->try_take(gripper_in_, &info_)) {
    if (!msg::valid(gripper_in_, &why_)) {
      refuse("gripper state");
      continue;
    }
    if (!from_held_writer(*gripper_source_, "gripper state")) continue;
    state_.gripper_position = gripper_in_.position;
    state_.gripper_moving = gripper_in_.moving;
    state_.gripper_ns = info_.received_mono_ns;
    state_.have_gripper = true;
  }
}

bool DdsRobot::read(int64_t /*now_ns*/, ArmState& state) {
  if (!limb_) throw Error("dds arm: read before configure");
  take_joint_states();
  if (gripper_reader_) take_gripper_states();
  state = state_;
  return fault_.empty();
}

void DdsRobot::write(const ArmCommand& command, int64_t now_ns) {
  if (!active_) throw Error("dds arm: write while not active");
  if (!fault_.empty()) throw Error("dds arm: " + fault_);
  check_command(command, layout_, name());
  if (command.send_joints) {
    for (size_t j = 0; j < joint_command_.command.size(); ++j) joint_command_.command[j] = command.q[j];
    joint_writer_->write(joint_command_, now_ns);
  }
  if (command.send_gripper) {
    gripper_command_.header.stamp = msg::Time::from_ns(now_ns);
    gripper_command_.position = command.gripper_position;
    gripper_command_.force = command.gripper_force;
    gripper_command_.command_id = command.gripper_command_id;
    gripper_writer_->write(gripper_command_, now_ns);
  }
}

void DdsRobot::deactivate() { active_ = false; }

std::vector<std::string> DdsRobot::drain_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

uint32_t DdsRobot::matched_readers() const { return joint_writer_ ? joint_writer_->matched_readers() : 0; }

}  // namespace grconv::robot
