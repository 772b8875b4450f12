// The baxter_core_msgs definitions in drivers/ros1/msg are the robot's interface: a ROS 1 publisher or
// subscriber whose md5 differs from the robot's never connects. The headers are generated at build time
// from those files, so these sums are the files' sums.
#include <gtest/gtest.h>

#include <baxter_core_msgs/AssemblyState.h>
#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/EndEffectorState.h>
#include <baxter_core_msgs/JointCommand.h>
#include <sensor_msgs/JointState.h>

#include <string>

namespace {

template <class M>
std::string md5() {
  return ros::message_traits::MD5Sum<M>::value();
}
template <class M>
std::string type() {
  return ros::message_traits::DataType<M>::value();
}

TEST(BaxterCoreMsgs, Md5SumsAreTheRobots) {
  EXPECT_EQ(md5<baxter_core_msgs::JointCommand>(), "19bfec8434dd568ab3c633d187c36f2e");
  EXPECT_EQ(md5<baxter_core_msgs::EndEffectorCommand>(), "c003234e90416f2ca02ac7837c42cbb7");
  EXPECT_EQ(md5<baxter_core_msgs::EndEffectorState>(), "ade777f069d738595bc19e246b8ec7a0");
  // RSDK 1.2; a robot on RSDK 1.1 or older sends d7ff2b9fa7d5f688665ce44db4ee2af8 (no `ready`).
  EXPECT_EQ(md5<baxter_core_msgs::AssemblyState>(), "356d9dd237ce73b2667da9235f541933");
  EXPECT_EQ(md5<sensor_msgs::JointState>(), "3066dcd76a6cfaef579bd0f34173e9fd");
}

TEST(BaxterCoreMsgs, TypeNamesAndConstants) {
  EXPECT_EQ(type<baxter_core_msgs::JointCommand>(), "baxter_core_msgs/JointCommand");
  EXPECT_EQ(type<baxter_core_msgs::EndEffectorCommand>(), "baxter_core_msgs/EndEffectorCommand");
  EXPECT_EQ(type<baxter_core_msgs::EndEffectorState>(), "baxter_core_msgs/EndEffectorState");
  EXPECT_EQ(type<baxter_core_msgs::AssemblyState>(), "baxter_core_msgs/AssemblyState");
  EXPECT_EQ(baxter_core_msgs::JointCommand::POSITION_MODE, 1);
  EXPECT_EQ(baxter_core_msgs::EndEffectorCommand::CMD_GO, "go");
  EXPECT_EQ(baxter_core_msgs::EndEffectorCommand::CMD_CALIBRATE, "calibrate");
  EXPECT_EQ(baxter_core_msgs::EndEffectorState::STATE_TRUE, 1);
  EXPECT_EQ(baxter_core_msgs::AssemblyState::ESTOP_SOURCE_USER, 1);
}

// The wire layout: a JointCommand serialises as mode, then the commands, then the names (ROS 1 order).
TEST(BaxterCoreMsgs, JointCommandSerialisesInFieldOrder) {
  baxter_core_msgs::JointCommand c;
  c.mode = 1;
  c.command = {0.5};
  c.names = {"left_s0"};
  const uint32_t size = ros::serialization::serializationLength(c);
  EXPECT_EQ(size, 4u + 4u + 8u + 4u + 4u + 7u);
  std::vector<uint8_t> buf(size);
  ros::serialization::OStream out(buf.data(), size);
  ros::serialization::serialize(out, c);
  EXPECT_EQ(buf[0], 1);   // mode, little-endian int32
  EXPECT_EQ(buf[4], 1);   // one command
  EXPECT_EQ(buf[16], 1);  // one name
  EXPECT_EQ(std::string(buf.begin() + 24, buf.end()), "left_s0");
}

}  // namespace
