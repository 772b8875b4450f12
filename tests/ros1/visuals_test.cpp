// What a ROS 1 user of RViz sees (grconv-edge and grconv-controller --ros1-publish) on a real roscore, checked
// by a rospy client (tests/ros1/ros1_visuals_check.py) with Debian's typed messages: grasps (ros1/grconv_msgs,
// genmsg's md5), the overlay image, the markers and the selected grasp arrive (rospy connects only on an equal
// md5), and tf2_ros looks up base -> the camera's optical frame and gets the hand-eye transform within 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "calib/task/demo_scene.hpp"
#include "common/json_lines.hpp"
#include "common/loopback_dds.hpp"
#include "model/base/scene_camera.hpp"
#include "ros_master.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

class Ros1Visuals : public RosMasterTest {
 protected:
  void SetUp() override {
    dds_env();  // the grasps reach the controller over DDS
    for (const char* p : {"grconv-controller", "grconv-sim-baxter", "grconv-edge"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    RosMasterTest::SetUp();
    // Our generated baxter_core_msgs and grconv_msgs, beside Debian's own packages.
    ::setenv("PYTHONPATH", (std::string(GRCONV_ROS1_PYTHONPATH) + ":" + GRCONV_ROS1_VISUALS_PYTHONPATH).c_str(), 1);
  }
  std::unique_ptr<ChildProcess> run(const std::string& path, std::vector<std::string> args, const std::string& tag) {
    args.insert(args.begin(), path);
    return std::make_unique<ChildProcess>(args, dir / (tag + ".out"), dir / (tag + ".err"));
  }
};

TEST_F(Ros1Visuals, RospyReceivesEveryTopicAndTf2FindsTheCamera) {
  const std::string scene_camera = source_path("scenes/camera.json");
  auto check = run("/usr/bin/python3",
                   {source_path("tests/ros1/ros1_visuals_check.py"), "", "base", "camera_color_optical_frame", "90"},
                   "check");
  auto sim = run(program("grconv-sim-baxter"), {}, "sim");
  auto controller = run(program("grconv-controller"),
                        {"--ros1-publish", "--cycles", "1", "--timeout", "150", "--grasp-timeout", "30",
                         "--scene-camera", scene_camera},
                        "controller");
  auto edge = run(program("grconv-edge"),
                  {"--source", "cornell:" + source_path("scenes"), "--model", source_path("models/default_int8.grcv"),
                   "--rate", "2", "--frames", "1000", "--ros1-publish"},
                  "edge");
  const int check_code = check->wait(150s);
  controller->signal(SIGTERM);
  edge->signal(SIGTERM);
  EXPECT_EQ(controller->wait(30s), 0) << controller->err();
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  sim->signal(SIGTERM);
  sim->wait(10s);
  ASSERT_EQ(check_code, 0) << check->out() << check->err() << "\n--- edge:\n"
                           << edge->err() << "\n--- controller:\n"
                           << controller->err();
  const json got = last_json_line(check->out());
  ASSERT_FALSE(got.is_discarded()) << check->out();

  EXPECT_EQ(got["grasps"]["frame_id"], "camera_color_optical_frame");
  EXPECT_EQ(got["grasps"]["image_width"], 640);
  EXPECT_EQ(got["overlay"]["encoding"], "rgb8");
  EXPECT_EQ(got["overlay"]["width"], 640);
  EXPECT_EQ(got["overlay"]["height"], 480);
  EXPECT_EQ(got["overlay"]["bytes"], 640 * 480 * 3);
  EXPECT_EQ(got["overlay"]["frame_id"], "camera_color_optical_frame");
  EXPECT_GE(got["markers"]["count"].get<int>(), 1);
  EXPECT_EQ(got["markers"]["first_action"], 3) << "DELETEALL first";
  EXPECT_EQ(got["target"]["frame_id"], "base");

  // The transform tf2_ros found is the controller's hand-eye (here: the scene camera on the demo table).
  const Eigen::Isometry3d want = task::base_T_camera_of(synth::read_scene_camera(scene_camera),
                                                        task::demo_base_T_table());
  const json& t = got["transform"];
  ASSERT_TRUE(t.is_object()) << got.dump();
  EXPECT_EQ(t["parent"], "base");
  EXPECT_EQ(t["child"], "camera_color_optical_frame");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(t["translation"][size_t(i)].get<double>(), want.translation()[i], 1e-6);
  const Eigen::Quaterniond q(want.linear());
  const auto r = t["rotation_xyzw"].get<std::vector<double>>();
  EXPECT_NEAR(std::abs(r[0] * q.x() + r[1] * q.y() + r[2] * q.z() + r[3] * q.w()), 1.0, 1e-6);
  const Eigen::Quaterniond got_q(r[3], r[0], r[1], r[2]);
  EXPECT_LT((got_q.toRotationMatrix() - want.linear()).cwiseAbs().maxCoeff(), 1e-6);

  // The target is the pose the controller planned (its summary).
  const json summary = last_json_line(controller->out());
  ASSERT_TRUE(summary.contains("grasp_pose_base")) << controller->out();
  for (size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(got["target"]["position"][i].get<double>(), summary["grasp_pose_base"]["position_m"][i].get<double>(),
                1e-6);
}

}  // namespace
}  // namespace grconv::testing
