// The arm on Baxter's DDS topics behind RobotInterface, the controller's choice of arm, a limb's joints inside a
// joint state, and the GraspArray → planner conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <thread>

#include "calib/kinematics/baxter.hpp"
#include "common/loopback_dds.hpp"
#include "grconv-controller/camera_grasps.hpp"
#include "drivers/robot/dds/dds_robot.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "grconv-controller/arm_joints.hpp"
#include "grconv-controller/make_robot.hpp"
#include "model/base/error.hpp"

namespace grconv::robot {
namespace {

using namespace std::chrono_literals;

const kin::JointVector kQ = (kin::JointVector() << 0.1, -0.5, 0.0, 0.7, 0.0, 1.2, -0.3).finished();

ArmCommand joints(const kin::JointVector& q) {
  ArmCommand c;
  c.send_joints = true;
  controller::set_joints(c.q, q);
  return c;
}

// A Baxter limb with its gripper, as the controller claims it.
JointLayout baxter_limb(kin::Limb limb, bool gripper = true) {
  return controller::arm_layout(kin::baxter_arm(limb), gripper);
}

// Reads until `done(state)` or the timeout.
template <class Done>
bool read_until(RobotInterface& arm, ArmState& state, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < deadline) {
    EXPECT_TRUE(arm.read(dds::wall_time_ns(), state)) << "one source only: no fault";
    if (done(state)) return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

TEST(DdsRobot, PublishesJointAndGripperCommandsWithTheCallersStamp) {
  grconv::testing::dds_env();
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> joint_reader(participant, topics::kLeftJointCommand, topics::kCommandQos);
  dds::Reader<msg::GripperCommand> gripper_reader(participant, topics::kLeftGripperCommand, topics::kCommandQos);
  DdsRobot arm(participant);
  EXPECT_THROW(arm.activate(), Error) << "before configure";
  arm.configure(baxter_limb(kin::Limb::left));
  EXPECT_THROW(arm.write(joints(kQ), 1), Error) << "not active";
  arm.activate();
  ASSERT_TRUE(joint_reader.wait_for_writers(1, 5000ms));
  ASSERT_TRUE(gripper_reader.wait_for_writers(1, 5000ms));
  EXPECT_EQ(arm.matched_readers(), 1u);
  const int64_t stamp = dds::wall_time_ns();
  ArmCommand both = joints(kQ);
  both.send_gripper = true;
  both.gripper_position = 30;
  both.gripper_force = 40;
  both.gripper_command_id = 7;
  arm.write(both, stamp);
  msg::JointCommand got;
  dds::SampleInfo info;
  ASSERT_TRUE(joint_reader.take(got, 5s, &info));
  EXPECT_EQ(got.mode, msg::JointCommand::position);
  EXPECT_EQ(got.names, kin::baxter_arm(kin::Limb::left).joint_names());
  EXPECT_EQ(got.command, std::vector<double>(kQ.data(), kQ.data() + kin::kArmDof));
  EXPECT_EQ(info.source_timestamp_ns, stamp);
  msg::GripperCommand g;
  ASSERT_TRUE(gripper_reader.take(g, 5s, &info));
  EXPECT_EQ(g.gripper, "left_gripper");
  EXPECT_EQ(g.command, msg::GripperCommand::go);
  EXPECT_EQ(g.position, 30);
  EXPECT_EQ(g.force, 40);
  EXPECT_EQ(g.command_id, 7u);
  EXPECT_EQ(g.header.stamp.to_ns(), stamp);
  // Bad commands send nothing, not even their valid part.
  ArmCommand nan = both;
  nan.q[3] = std::nan("");
  EXPECT_THROW(arm.write(nan, stamp), Error);
  ArmCommand wide = both;
  wide.gripper_position = 101;
  EXPECT_THROW(arm.write(wide, stamp), Error);
  EXPECT_FALSE(joint_reader.take(got, 200ms));
  EXPECT_FALSE(gripper_reader.take(g, 10ms));
  EXPECT_THROW(arm.configure(baxter_limb(kin::Limb::left)), Error) << "while active";
  arm.deactivate();
  EXPECT_THROW(arm.write(both, stamp), Error);
  EXPECT_TRUE(arm.fault().empty());
}

TEST(DdsRobot, ReadsTheLimbByNameInStampOrderAndTheGripper) {
  grconv::testing::dds_env();
  const dds::Participant participant;
  dds::Writer<msg::JointState> joint_writer(participant, topics::kJointStates, topics::kStateQos);
  dds::Writer<msg::GripperState> gripper_writer(participant, topics::kRightGripperState, topics::kStateQos);
  DdsRobot arm(participant);
  arm.configure(baxter_limb(kin::Limb::right));
  arm.activate();
  ASSERT_TRUE(joint_writer.wait_for_readers(1, 5000ms));
  ASSERT_TRUE(gripper_writer.wait_for_readers(1, 5000ms));
  ArmState state;
  ASSERT_TRUE(arm.read(dds::wall_time_ns(), state));
  EXPECT_FALSE(state.have_joints);
  EXPECT_FALSE(state.have_gripper);

  // Both limbs and the head, in the publisher's order: the right limb's seven are picked by name.
  msg::JointState s;
  s.name = {"head_pan", "left_s0", "right_w2", "right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1"};
  s.position = {0.5, 0.9, 7, 1, 2, 3, 4, 5, 6};
  const int64_t t0 = dds::wall_time_ns();
  s.header.stamp = msg::Time::from_ns(t0);
  const int64_t before = dds::monotonic_ns();
  joint_writer.write(s, t0 - 3'000'000'000);  // a sender's clock 3 s behind ours: it does not age the state
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.have_joints; }));
  EXPECT_EQ(controller::joint_vector(state.q), (kin::JointVector() << 1, 2, 3, 4, 5, 6, 7).finished());
  EXPECT_GE(state.joints_ns, before) << "the reception, on our CLOCK_MONOTONIC";
  EXPECT_LE(state.joints_ns, dds::monotonic_ns());

  // An older stamp (a replay, a second publisher) is dropped and counted; a newer one is used.
  s.position[3] = 9;
  s.header.stamp = msg::Time::from_ns(t0 - 1'000'000);
  joint_writer.write(s);
  ASSERT_TRUE(read_until(arm, state, [&](const ArmState&) { return arm.joint_states_ignored() == 1; }));
  EXPECT_EQ(state.q[0], 1);
  s.header.stamp = msg::Time::from_ns(t0 + 1'000'000);
  joint_writer.write(s);
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.q[0] == 9; }));

  // A state without the limb is refused with a reason, logged once.
  EXPECT_TRUE(arm.drain_events().empty());
  msg::JointState partial = s;
  partial.name[2] = "right_w3";
  for (int i = 2; i <= 3; ++i) {
    partial.header.stamp = msg::Time::from_ns(t0 + i * 1'000'000);
    joint_writer.write(partial);
    ASSERT_TRUE(joint_writer.wait_for_acks(5000ms));  // acknowledged: in the arm's reader, for this read to take
    ASSERT_TRUE(arm.read(dds::wall_time_ns(), state));
  }
  const std::vector<std::string> events = arm.drain_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("lacks right_w2"), std::string::npos) << events[0];
  EXPECT_EQ(state.q[0], 9) << "untouched by the refused states";

  msg::GripperState g;
  g.gripper = "right_gripper";
  g.position = 42;
  g.moving = true;
  const int64_t before_gripper = dds::monotonic_ns();
  gripper_writer.write(g, t0 + 7);
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.have_gripper; }));
  EXPECT_EQ(state.gripper_position, 42);
  EXPECT_TRUE(state.gripper_moving);
  EXPECT_GE(state.gripper_ns, before_gripper);
  EXPECT_LE(state.gripper_ns, dds::monotonic_ns());
}

msg::JointState right_limb_state(double s0, int64_t stamp_ns) {
  msg::JointState s;
  s.name = {"right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"};
  s.position = {s0, 0, 0, 0, 0, 0, 0};
  s.header.stamp = msg::Time::from_ns(stamp_ns);
  return s;
}

// One source of joint states: a restarted writer (the old one deleted) is taken; a second live one is a fault
// that names it; a sample stamped beyond the tolerance ahead of our clock, or naming a joint twice, is refused.
TEST(DdsRobot, HoldsOneJointStateWriterAndFaultsOnASecondLiveOne) {
  grconv::testing::dds_env();
  const dds::Participant participant;
  DdsRobot arm(participant);
  arm.configure(baxter_limb(kin::Limb::right));
  arm.activate();
  ArmState state;
  auto first = std::make_unique<dds::Writer<msg::JointState>>(participant, topics::kJointStates, topics::kStateQos);
  ASSERT_TRUE(first->wait_for_readers(1, 5000ms));
  first->write(right_limb_state(0.1, dds::wall_time_ns()));
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.have_joints; }));
  EXPECT_EQ(state.q[0], 0.1);

  // Stamped 5 s ahead of this host's clock: refused, counted, logged; then a joint named twice.
  msg::JointState ahead = right_limb_state(0.2, dds::wall_time_ns() + 5'000'000'000);
  first->write(ahead);
  ASSERT_TRUE(read_until(arm, state, [&](const ArmState&) { return arm.joint_states_ignored() == 1; }));
  msg::JointState twice = right_limb_state(0.3, dds::wall_time_ns());
  twice.name[6] = "right_s0";
  first->write(twice);
  ASSERT_TRUE(first->wait_for_acks(5000ms));  // acknowledged: in the arm's reader, for this read to take
  ASSERT_TRUE(arm.read(dds::wall_time_ns(), state));
  EXPECT_EQ(state.q[0], 0.1) << "neither was used";
  const std::vector<std::string> refused = arm.drain_events();
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_NE(refused[0].find("ahead of this host's clock"), std::string::npos) << refused[0];
  EXPECT_NE(refused[1].find("names 'right_s0' twice"), std::string::npos) << refused[1];

  // The writer restarts: the old one is deleted, the new one is the source (its stamps compared afresh).
  first.reset();
  dds::Writer<msg::JointState> restarted(participant, topics::kJointStates, topics::kStateQos);
  restarted.write(right_limb_state(0.4, dds::wall_time_ns() - 1'000'000'000));
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.q[0] == 0.4; }));
  const std::vector<std::string> replaced = arm.drain_events();
  ASSERT_EQ(replaced.size(), 1u);
  EXPECT_NE(replaced[0].find("replaces writer (handle"), std::string::npos) << replaced[0];

  // A second live writer: its sample is not used, and the arm faults naming both.
  dds::Writer<msg::JointState> stray(participant, topics::kJointStates, topics::kStateQos);
  stray.write(right_limb_state(0.9, dds::wall_time_ns()));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (arm.read(dds::wall_time_ns(), state) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(arm.read(dds::wall_time_ns(), state));
  EXPECT_EQ(state.q[0], 0.4) << "the stray's joints were used";
  EXPECT_NE(arm.fault().find("joint states from a second live writer"), std::string::npos) << arm.fault();
  EXPECT_NE(arm.fault().find(" while writer "), std::string::npos) << "the held writer is named too: " << arm.fault();
  EXPECT_THROW(arm.write(joints(kQ), dds::wall_time_ns()), Error) << "nothing is sent after the fault";
}

// Not Baxter-shaped: three joints named by the caller, in its order, and no gripper claimed. The command
// carries the layout's names, the state is picked by them, and nothing of the gripper is created or sent.
TEST(DdsRobot, CarriesAnyJointLayoutAndNoGripperUnlessClaimed) {
  grconv::testing::dds_env();
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> joint_reader(participant, topics::kLeftJointCommand, topics::kCommandQos);
  dds::Reader<msg::GripperCommand> gripper_reader(participant, topics::kLeftGripperCommand, topics::kCommandQos);
  dds::Writer<msg::JointState> joint_writer(participant, topics::kJointStates, topics::kStateQos);
  DdsRobot arm(participant);
  try {
    arm.configure({"middle", {"a"}, false});
    FAIL() << "a limb Baxter's topics do not have";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("limb 'middle'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(arm.configure({"left", {"a", "a"}, false}), Error) << "a joint named twice";
  const JointLayout layout{"left", {"left_e1", "head_pan", "left_s0"}, /*gripper=*/false};
  arm.configure(layout);
  arm.activate();
  ASSERT_TRUE(joint_reader.wait_for_writers(1, 5000ms));
  ASSERT_TRUE(joint_writer.wait_for_readers(1, 5000ms));
  EXPECT_FALSE(gripper_reader.wait_for_writers(1, 200ms)) << "a gripper writer without the gripper claimed";

  const double q[3] = {0.5, -0.25, 0.125};
  ArmCommand c;
  c.send_joints = true;
  c.q = JointValues(q, 3);
  arm.write(c, dds::wall_time_ns());
  msg::JointCommand got;
  ASSERT_TRUE(joint_reader.take(got, 5s));
  EXPECT_EQ(got.names, layout.joints);
  EXPECT_EQ(got.command, std::vector<double>(q, q + 3));

  msg::JointState s;
  s.name = {"left_s0", "left_s1", "head_pan", "left_e1"};
  s.position = {1, 2, 3, 4};
  s.header.stamp = msg::Time::from_ns(dds::wall_time_ns());
  joint_writer.write(s);
  ArmState state;
  ASSERT_TRUE(read_until(arm, state, [](const ArmState& a) { return a.have_joints; }));
  ASSERT_EQ(state.q.size(), 3u);
  EXPECT_EQ(state.q[0], 4);  // left_e1
  EXPECT_EQ(state.q[1], 3);  // head_pan
  EXPECT_EQ(state.q[2], 1);  // left_s0
  EXPECT_FALSE(state.have_gripper);

  ArmCommand gripper;
  gripper.send_gripper = true;
  try {
    arm.write(gripper, dds::wall_time_ns());
    FAIL() << "a gripper command without the gripper claimed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("claimed no gripper"), std::string::npos) << e.what();
  }
  try {
    arm.write(joints(kQ), dds::wall_time_ns());
    FAIL() << "seven set-points for three joints";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("7 set-points for 3 joints"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(joint_reader.take(got, 200ms)) << "a refused command was sent";
}

TEST(MakeRobot, PicksTheArmBySpecAndNamesTheAcceptedForms) {
  grconv::testing::dds_env();
  const dds::Participant participant;
  const auto arm = controller::make_robot("dds", participant, {});
  EXPECT_STREQ(arm->name(), "dds arm");
  try {
    controller::make_robot("serial:/dev/ttyS0", participant, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--joint-sink 'serial:/dev/ttyS0': expected dds, can:"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(controller::make_robot("can:", participant, {}), Error) << "a CAN arm needs its bus";
  EXPECT_THROW(controller::make_robot("can:sim", participant, {kin::Limb::left, "/nonexistent.yaml"}), Error);
}

TEST(LimbJoints, ExtractsOneLimbInAnyOrderAndRejectsBadStates) {
  LimbJoints left(kin::baxter_arm(kin::Limb::left).joint_names());
  std::vector<std::string> names{"head_pan", "right_s0", "left_w2", "left_s0", "left_s1",
                                 "left_e0",  "left_e1",  "left_w0", "left_w1"};
  std::vector<double> positions{0.5, 0.9, 7, 1, 2, 3, 4, 5, 6};
  JointValues q;
  ASSERT_TRUE(left.extract(names, positions, q));
  EXPECT_EQ(controller::joint_vector(q), (kin::JointVector() << 1, 2, 3, 4, 5, 6, 7).finished());
  positions[3] = 1.5;  // same names: the resolved indices are reused
  ASSERT_TRUE(left.extract(names, positions, q));
  EXPECT_EQ(q[0], 1.5);
  std::string why;
  std::vector<std::string> missing = names;
  missing[2] = "left_w3";
  EXPECT_FALSE(left.extract(missing, positions, q, &why));
  EXPECT_NE(why.find("left_w2"), std::string::npos) << why;
  std::vector<double> nan = positions;
  nan[4] = std::nan("");
  EXPECT_FALSE(left.extract(names, nan, q, &why));
  EXPECT_NE(why.find("non-finite left_s1"), std::string::npos) << why;
  std::vector<double> ragged = positions;
  ragged.pop_back();
  EXPECT_FALSE(left.extract(names, ragged, q, &why));
  EXPECT_EQ(q[0], 1.5);  // untouched by the rejected states
  ASSERT_TRUE(left.extract(names, positions, q)) << "the names resolved again after a different list";
}

TEST(CameraGrasps, ConvertsEveryGraspInOrderReusingTheStorage) {
  msg::GraspArray a;
  msg::Grasp g;
  g.u = 10;
  g.v = 20;
  g.angle = 0.5f;
  g.quality = 0.9f;
  g.x = 0.1f;
  g.y = -0.2f;
  g.z = 0.7f;
  g.depth_valid = true;
  a.grasps = {g, g};
  a.grasps[1].u = 11;
  a.grasps[1].depth_valid = false;
  std::vector<task::CameraGrasp> out(5);
  out.reserve(8);
  const auto* storage = out.data();
  msg::to_camera_grasps(a, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.data(), storage);
  EXPECT_EQ(out[0].u, 10);
  EXPECT_EQ(out[0].v, 20);
  EXPECT_FLOAT_EQ(float(out[0].angle), 0.5f);
  EXPECT_FLOAT_EQ(float(out[0].quality), 0.9f);
  EXPECT_TRUE(out[0].p_camera.isApprox(Eigen::Vector3d(0.1f, -0.2f, 0.7f)));
  EXPECT_TRUE(out[0].depth_valid);
  EXPECT_EQ(out[1].u, 11);
  EXPECT_FALSE(out[1].depth_valid);
}

}  // namespace
}  // namespace grconv::robot
