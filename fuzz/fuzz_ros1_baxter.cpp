// A real Baxter's ROS 1 topics as grconv-controller's ros1 robot receives them, with no master: the input's first
// byte picks the limb, the rest is a sequence of messages, each a topic byte (/robot/joint_states,
// /robot/state, the limb's gripper state), a 16-bit little-endian length and the body TCPROS carries. roscpp
// deserialises each (sensor_msgs/JointState, baxter_core_msgs AssemblyState and EndEffectorState) and
// Ros1Baxter's callback takes it; the control thread's read() and drain_events() follow every message.
// Checks (restated from ros1_baxter.hpp): the joints read are the limb's seven, by name, from the newest joint
// state that has them all, finite; the gripper position only ever finite; an e-stop or error state faults, and a
// fault never clears by itself; events are never empty lines.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "calib/kinematics/baxter.hpp"
#include "drivers/ros1/ros1_baxter.hpp"
#include "fuzz/camera_checks.hpp"
#include "fuzz/ros1_wire.hpp"

using namespace grconv;
using fuzz::require;
using Topic = ros1::Ros1Baxter::Topic;

namespace {

// The joints a JointState sets, as the contract says: all seven limb joints by name (the first of a repeated
// name), names and positions of one length, all finite. False when the state must be ignored.
bool expected_joints(const std::vector<std::string>& limb_names, const std::vector<std::string>& names,
                     const std::vector<double>& positions, kin::JointVector& q) {
  if (names.size() != positions.size()) return false;
  for (size_t i = 0; i < limb_names.size(); ++i) {
    size_t k = 0;
    while (k < names.size() && names[k] != limb_names[i]) ++k;
    if (k == names.size() || !std::isfinite(positions[k])) return false;
    q[Eigen::Index(i)] = positions[k];
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const kin::Limb limb = data[0] % 2 ? kin::Limb::right : kin::Limb::left;
  std::vector<std::string> limb_names;
  const kin::ArmModel arm = kin::baxter_arm(limb);
  for (int i = 0; i < kin::kArmDof; ++i) limb_names.push_back(arm.joint_name(i));
  ros1::Ros1Baxter robot;
  robot.configure({std::string(kin::limb_name(limb)), limb_names, /*gripper=*/true});
  robot::ArmState state, before;
  robot.read(0, before);  // sized by the layout: the check below compares like with like
  bool faulted = false;
  std::vector<std::string> names;
  std::vector<double> positions;
  size_t at = 1;
  while (size - at >= 3) {
    const Topic topic = Topic(data[at] % 3);
    uint16_t len;
    std::memcpy(&len, data + at + 1, 2);
    at += 3;
    const size_t n = std::min<size_t>(len, size - at);
    const uint8_t* body = data + at;
    at += n;
    if (topic == Topic::joint_states && !fuzz::ros1_sequences_fit(fuzz::Ros1Message::joint_state, body, n)) continue;
    const bool delivered = robot.deliver_serialized(topic, body, n);
    const bool ok = robot.read(0, state);  // at 0 ns: the no-/robot/state timeout never fires here
    for (const std::string& e : robot.drain_events()) require(!e.empty());
    if (faulted) require(!ok && !robot.fault().empty());  // a fault is for good
    faulted = !ok;
    if (delivered && topic == Topic::robot_state && n >= 4 && (body[2] || body[3])) require(!ok);  // stopped, error
    if (delivered && topic == Topic::joint_states) {
      require(fuzz::ros1_joint_state(body, n, names, positions));
      kin::JointVector q;
      // The measured joints change only to this message's (a refused
      // message: a joint named twice or missing, non-finite, from a second node, leaves them as they were).
      if (!(state.q == before.q))
        require(expected_joints(limb_names, names, positions, q) &&
                Eigen::Map<const kin::JointVector>(state.q.data()) == q && state.q.size() == limb_names.size());
    }
    if (delivered && topic == Topic::gripper_state && n >= 24) {
      float position;
      std::memcpy(&position, body + 20, 4);  // after the stamp, the id and eight state bytes
      if (std::isfinite(position)) require(state.have_gripper && state.gripper_position == double(position));
    }
    if (state.have_joints) require(state.q.all_finite());
    if (state.have_gripper) require(std::isfinite(state.gripper_position));
    before = state;
  }
  return 0;
}
