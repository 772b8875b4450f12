// Topics under a ROS 2 namespace (several cameras and arms on one domain): the names, the namespace rules ROS 2
// applies, and the lookup grconv-echo uses.
#include <gtest/gtest.h>

#include "drivers/dds/topics.hpp"
#include "model/base/error.hpp"

namespace grconv::topics {
namespace {

TEST(TopicNamespace, NoNamespaceKeepsTheTopics) {
  EXPECT_EQ(in_namespace("", kGrasps), "rt/grconv/grasps");
  EXPECT_EQ(in_namespace("/", kStatus), "rt/grconv/status");
}

TEST(TopicNamespace, NamespacePrefixesTheTopicAsRos2NodeNamespacesDo) {
  EXPECT_EQ(in_namespace("cam1", kGrasps), "rt/cam1/grconv/grasps");
  EXPECT_EQ(in_namespace("/cam1", kStatus), "rt/cam1/grconv/status");
  EXPECT_EQ(in_namespace("/cell_2/left_cam/", kGrasps), "rt/cell_2/left_cam/grconv/grasps");
  EXPECT_EQ(in_namespace("armA", kLeftJointCommand), "rt/armA/robot/limb/left/joint_command");
  EXPECT_EQ(in_namespace("armA", kJointStates), "rt/armA/robot/joint_states");
}

TEST(TopicNamespace, InvalidNamespacesAreRefusedWithTheRule) {
  for (const char* bad : {"1cam", "cam/2x/9", "cam-1", "cam 1", "cam//1", "//", "cam.1", "~cam", "cam1/{node}"}) {
    EXPECT_THROW(normalize_namespace(bad), Error) << bad;
  }
  try {
    normalize_namespace("cam-1");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("letters, digits"), std::string::npos) << e.what();
  }
  EXPECT_THROW(normalize_namespace(std::string(129, 'a')), Error);
  EXPECT_EQ(normalize_namespace(std::string(128, 'a')), std::string(128, 'a'));
  EXPECT_EQ(normalize_namespace("/a1/_b/"), "a1/_b");
}

TEST(TopicNamespace, ResolveFindsNamespacedTopicsOfOurs) {
  const auto plain = resolve_topic("/grconv/grasps");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->dds_name, "rt/grconv/grasps");
  EXPECT_EQ(plain->info->type, MessageType::grasp_array);

  const auto cam = resolve_topic("/cell/cam1/grconv/status");
  ASSERT_TRUE(cam);
  EXPECT_EQ(cam->dds_name, "rt/cell/cam1/grconv/status");
  EXPECT_EQ(cam->info->type, MessageType::edge_status);
  EXPECT_EQ(cam->info->qos.reliability, kStatusQos.reliability);

  const auto arm = resolve_topic("rt/armB/robot/end_effector/right_gripper/state");
  ASSERT_TRUE(arm);
  EXPECT_EQ(arm->info->type, MessageType::gripper_state);

  EXPECT_FALSE(resolve_topic("/cam1/grconv/nothing"));
  EXPECT_FALSE(resolve_topic("/1cam/grconv/grasps"));  // not a valid namespace
  EXPECT_FALSE(resolve_topic("/cam1grconv/grasps"));   // not on a token boundary
  EXPECT_FALSE(resolve_topic("rt//grconv/grasps"));
}

}  // namespace
}  // namespace grconv::topics
