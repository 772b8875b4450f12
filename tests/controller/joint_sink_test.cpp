// The joint-command sink interface and its DDS implementation; a limb's joints inside a JointState.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "common/loopback_dds.hpp"
#include "drivers/dds/domain_lease.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/robot/dds_joint_sink.hpp"
#include "drivers/robot/limb_joints.hpp"

namespace grconv::robot {
namespace {

using namespace std::chrono_literals;

dds::DomainLease& dds_setup() {
  grconv::testing::use_loopback_dds();
  static dds::DomainLease lease;
  return lease;
}

TEST(DdsJointCommandSink, PublishesPositionCommandsWithTheCallersStamp) {
  dds_setup();
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> reader(participant, topics::kLeftJointCommand, topics::kCommandQos);
  DdsJointCommandSink sink(participant, topics::kLeftJointCommand);
  const std::vector<double> q{0.1, -0.5, 0.0, 0.7, 0.0, 1.2, -0.3};
  EXPECT_THROW(sink.activate(), std::exception);           // before configure
  EXPECT_THROW(sink.write(q, 1), std::exception);          // not active
  const auto names = limb_joint_names(kin::Limb::left);
  sink.configure(names);
  sink.activate();
  ASSERT_TRUE(reader.wait_for_writers(1, 5000ms));
  const int64_t stamp = dds::wall_time_ns();
  sink.write(q, stamp);
  msg::JointCommand got;
  dds::SampleInfo info;
  ASSERT_TRUE(reader.take(got, 5s, &info));
  EXPECT_EQ(got.mode, msg::JointCommand::position);
  EXPECT_EQ(got.names, names);
  EXPECT_EQ(got.command, q);
  EXPECT_EQ(info.source_timestamp_ns, stamp);
  // Bad writes send nothing.
  EXPECT_THROW(sink.write(std::vector<double>(6, 0.0), stamp), std::exception);
  std::vector<double> nan = q;
  nan[3] = std::nan("");
  EXPECT_THROW(sink.write(nan, stamp), std::exception);
  EXPECT_FALSE(reader.take(got, 200ms));
  EXPECT_THROW(sink.configure(names), std::exception);  // while active
  sink.deactivate();
  EXPECT_THROW(sink.write(q, stamp), std::exception);
  const std::vector<std::string> twice{"left_s0", "left_s0"};
  EXPECT_THROW(sink.configure(twice), std::exception);
  EXPECT_THROW(sink.configure(std::vector<std::string>{}), std::exception);
}

TEST(LimbJoints, ExtractsOneLimbInAnyOrderAndRejectsBadStates) {
  LimbJoints left(kin::Limb::left);
  msg::JointState s;
  // Right limb first, left shuffled, plus a head joint.
  s.name = {"head_pan", "right_s0", "left_w2", "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1"};
  s.position = {0.5, 0.9, 7, 1, 2, 3, 4, 5, 6};
  kin::JointVector q;
  ASSERT_TRUE(left.extract(s, q));
  EXPECT_EQ(q, (kin::JointVector() << 1, 2, 3, 4, 5, 6, 7).finished());
  s.position[3] = 1.5;  // same names: the resolved indices are reused
  ASSERT_TRUE(left.extract(s, q));
  EXPECT_EQ(q[0], 1.5);
  std::string why;
  msg::JointState missing = s;
  missing.name[2] = "left_w3";
  EXPECT_FALSE(left.extract(missing, q, &why));
  EXPECT_NE(why.find("left_w2"), std::string::npos) << why;
  msg::JointState nan = s;
  nan.position[4] = std::nan("");
  EXPECT_FALSE(left.extract(nan, q, &why));
  msg::JointState ragged = s;
  ragged.position.pop_back();
  EXPECT_FALSE(left.extract(ragged, q, &why));
  EXPECT_EQ(q[0], 1.5);  // untouched by the rejected states
}

}  // namespace
}  // namespace grconv::robot
