// The cell-calibration tests' camera, run as a separate process: the test binary re-executes itself with
// GRCONV_TEST_BOARD_CAMERA=<camera.json> and this file's static initialiser, before gtest's main, turns that process
// into a camera that sees the board the simulated arm holds. Each frame: the arm's newest measured joints (read
// through the controller's DDS arm, the same RobotInterface, never commanded) → forward kinematics → the board's
// true mount on the tool → the true camera pose → a rendered 8-bit board image (blurred, with Gaussian grey-level
// noise; tests/calib/synthetic_views.hpp) published as a ROS 2 camera driver does (colour rgb8, depth 16UC1, camera
// info) on <ns>/color/image_raw, <ns>/aligned_depth_to_color/image_raw, <ns>/color/camera_info. With "hide_board"
// the frames show an empty view. The truth stays in the test: the calibration sees only the images. With "arm":
// "ros1" the joints come from a simulated Baxter's ROS 1 topics (Ros1Baxter as its own node; activate() subscribes, and
// asks the robot to enable as the calibration does; the camera never commands).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/synthetic_views.hpp"
#include "calib/task/demo_scene.hpp"
#include "drivers/camera/intrinsics_lookup.hpp"
#include "drivers/camera/image_topics.hpp"
#include "drivers/dds/dds.hpp"
#include "grconv-controller/arm_joints.hpp"
#include "grconv-controller/make_robot.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"
#include "sensor_msgs.h"
#ifdef GRCONV_WITH_ROS1
#include "drivers/ros1/ros1_baxter.hpp"
#endif

namespace {

using nlohmann::json;
volatile std::sig_atomic_t g_stop = 0;

Eigen::Isometry3d pose_of(const json& j) {
  const auto t = j.at("translation_m").get<std::vector<double>>();
  const auto q = j.at("rotation_xyzw").get<std::vector<double>>();
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  p.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return p;
}

void set_header(std_msgs_msg_dds__Header_& h, int64_t stamp_ns) {
  h.stamp.sec = int32_t(stamp_ns / 1'000'000'000);
  h.stamp.nanosec = uint32_t(stamp_ns % 1'000'000'000);
  std::snprintf(h.frame_id, sizeof h.frame_id, "%s", "camera_color_optical_frame");
}

void fill(sensor_msgs_msg_dds__Image_& m, int w, int h, const char* encoding, uint32_t step,
          std::vector<uint8_t>& bytes) {
  m.width = uint32_t(w);
  m.height = uint32_t(h);
  m.encoding = const_cast<char*>(encoding);
  m.is_bigendian = 0;
  m.step = step;
  m.data._buffer = bytes.data();
  m.data._length = m.data._maximum = uint32_t(bytes.size());
  m.data._release = false;
}

int run_camera(const char* path) {
  using namespace grconv;
  try {
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    std::ifstream in(path);
    const json j = json::parse(in);
    // The truth: a pose and a 640×480, f = 600 px pinhole, or a synthetic scene's camera.json on the demo table
    // (its intrinsics too), as the demo's camera.
    Eigen::Isometry3d base_T_camera;
    calib::CameraIntrinsics k;
    if (j.contains("scene_camera_file")) {
      const synth::SceneCamera scene = synth::read_scene_camera(j.at("scene_camera_file").get<std::string>());
      base_T_camera = task::base_T_camera_of(scene, task::demo_base_T_table());
      k = camera::scene_camera_intrinsics(scene);
    } else {
      base_T_camera = pose_of(j.at("base_T_camera"));
      k.width = 640;
      k.height = 480;
      k.fx = k.fy = 600;
      k.cx = (k.width - 1) / 2.0;
      k.cy = (k.height - 1) / 2.0;
    }
    const Eigen::Isometry3d tool_T_board = pose_of(j.at("tool_T_board"));
    const calib::Chessboard board{j.value("cols", 9), j.value("rows", 6), j.value("square_m", 0.025)};
    const bool hide_board = j.value("hide_board", false);
    const double rate = j.value("rate_hz", 15.0);
    const kin::Limb limb = kin::parse_limb(j.value("limb", "left"));
    const kin::ArmModel arm = kin::baxter_arm(limb);
    const camera::ImageTopics topics = camera::default_image_topics(j.value("namespace", "camera"));
    const auto dds_topic = [](const std::string& t) { return "rt" + (t.starts_with('/') ? t : "/" + t); };

    const dds::Participant participant;
    std::unique_ptr<robot::RobotInterface> robot;
    if (j.value("arm", "dds") == "ros1") {
#ifdef GRCONV_WITH_ROS1
      ros1::Ros1BaxterOptions options;
      options.node_name = "grconv_test_board_camera";  // a node name of its own: ROS 1 drops a duplicate's first
      robot = std::make_unique<ros1::Ros1Baxter>(options);
      controller::configure_arm(*robot, arm, /*gripper=*/false);
      robot->activate();
#else
      throw Error("this build has no ROS 1");
#endif
    } else {
      robot = controller::make_robot("dds", participant, {limb, "", j.value("robot_namespace", "")});
      controller::configure_arm(
          *robot, arm, /*gripper=*/false);  // measurements only: this camera never activates or commands the arm
    }
    const dds::QosSpec qos{dds::Reliability::best_effort, dds::Durability::volatile_, 5};
    dds::RawWriter colour_writer(participant, &sensor_msgs_msg_dds__Image__desc, dds_topic(topics.colour), qos);
    dds::RawWriter depth_writer(participant, &sensor_msgs_msg_dds__Image__desc, dds_topic(topics.depth), qos);
    dds::RawWriter info_writer(participant, &sensor_msgs_msg_dds__CameraInfo__desc, dds_topic(topics.camera_info), qos);
    std::vector<uint8_t> rgb_bytes(size_t(k.width * k.height * 3)), depth_bytes(size_t(k.width * k.height * 2));
    for (size_t i = 0; i < depth_bytes.size(); i += 2) {  // a flat 0.6 m: the calibration reads colour only
      const uint16_t mm = 600;
      std::memcpy(&depth_bytes[i], &mm, 2);
    }
    sensor_msgs_msg_dds__Image_ colour{}, depth{};
    sensor_msgs_msg_dds__CameraInfo_ info{};
    double d[5] = {0, 0, 0, 0, 0};
    info.width = uint32_t(k.width);
    info.height = uint32_t(k.height);
    info.distortion_model = const_cast<char*>("plumb_bob");
    info.d._buffer = d;
    info.d._length = info.d._maximum = 5;
    info.d._release = false;
    const double K[9] = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1},
                 P[12] = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    std::copy(K, K + 9, info.k);
    std::copy(R, R + 9, info.r);
    std::copy(P, P + 12, info.p);
    robot::ArmState state;
    cv::Mat rgb;
    uint64_t frames = 0;
    auto next = std::chrono::steady_clock::now();
    while (!g_stop) {
      robot->read(dds::wall_time_ns(), state);
      if (state.have_joints) {
        cv::Mat grey;
        if (hide_board) {
          grey = cv::Mat(k.height, k.width, CV_8U, cv::Scalar(120));
        } else {
          const Eigen::Isometry3d camera_T_board = base_T_camera.inverse() *
                                                   kin::forward_kinematics(arm, controller::joint_vector(state.q)) *
                                                   tool_T_board;
          const Eigen::AngleAxisd aa(camera_T_board.linear());
          const Eigen::Vector3d rv = aa.axis() * aa.angle(), tv = camera_T_board.translation();
          grey = calib::synthetic::render_board(k, board, cv::Vec3d(rv.x(), rv.y(), rv.z()),
                                                cv::Vec3d(tv.x(), tv.y(), tv.z()));
        }
        cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
        std::memcpy(rgb_bytes.data(), rgb.data, rgb_bytes.size());
        const int64_t stamp = dds::wall_time_ns();
        set_header(colour.header, stamp);
        set_header(depth.header, stamp);
        set_header(info.header, stamp);
        fill(colour, k.width, k.height, "rgb8", uint32_t(k.width * 3), rgb_bytes);
        fill(depth, k.width, k.height, "16UC1", uint32_t(k.width * 2), depth_bytes);
        info_writer.write(&info, stamp);
        depth_writer.write(&depth, stamp);
        colour_writer.write(&colour, stamp);
        if (++frames == 1) std::fprintf(stderr, "board camera: first frame published\n");
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1 / rate));
      std::this_thread::sleep_until(next);
    }
    std::fprintf(stderr, "board camera: %llu frames\n", static_cast<unsigned long long>(frames));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "board camera: %s\n", e.what());
    return 1;
  }
}

const bool g_board_camera = [] {
  if (const char* path = std::getenv("GRCONV_TEST_BOARD_CAMERA")) std::exit(run_camera(path));
  return false;
}();

}  // namespace
