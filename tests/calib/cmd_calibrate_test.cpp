// `grconv calibrate intrinsics|hand-eye` end to end on rendered chessboard images: detection, PnP,
// calibration, and the JSON files it writes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calib/calib_file.hpp"
#include "calib/frames.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/inverse.hpp"
#include "calib/task/demo_scene.hpp"
#include "common/shared_data.hpp"
#include "synthetic_views.hpp"

namespace grconv::calib {
namespace {

using namespace synthetic;

struct CliRun {
  int code;
  std::string err;
};

CliRun grconv(const std::string& args, const std::string& dir) {
  const std::string bin = std::string(GRCONV_BIN_DIR) + "/grconv";
  EXPECT_TRUE(std::filesystem::exists(bin)) << bin << " is not built";
  const std::string cmd = bin + " " + args + " > " + dir + "/out.txt 2> " + dir + "/err.txt";
  const int status = std::system(cmd.c_str());
  std::ifstream e(dir + "/err.txt");
  std::stringstream ss;
  ss << e.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

TEST(CalibrateCli, IntrinsicsFromAFolderOfImages) {
  grconv::testing::TempDir dir;
  const std::string images = dir / "images";
  std::filesystem::create_directories(images);
  CameraIntrinsics truth = truth_camera();
  truth.distortion = {};
  const Chessboard board{9, 6, 0.025};
  std::mt19937_64 rng(12);
  int written = 0;
  while (written < 14) {
    cv::Vec3d rvec, tvec;
    std::vector<cv::Point2f> px;
    if (!random_board_view(truth, board, rng, rvec, tvec, px)) continue;
    cv::imwrite(images + "/view" + std::to_string(written++) + ".png", render_board(truth, board, rvec, tvec));
  }
  cv::imwrite(images + "/blank.png", cv::Mat(480, 640, CV_8U, cv::Scalar(200)));  // skipped with a message
  const CliRun r = grconv(
      "calibrate intrinsics --images " + images + " --board 9x6 --square 0.025 --out " + (dir / "k.json"), dir.str());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("blank.png: board not found"), std::string::npos) << r.err;
  const CameraIntrinsics k = read_intrinsics(dir / "k.json");
  EXPECT_LT(std::abs(k.fx - truth.fx) / truth.fx, 0.005);
  EXPECT_LT(std::abs(k.fy - truth.fy) / truth.fy, 0.005);
  EXPECT_EQ(k.width, 640);

  EXPECT_NE(grconv("calibrate intrinsics --images " + (dir / "nope") + " --out x.json", dir.str()).code, 0);
  const CliRun bad = grconv("calibrate intrinsics --images " + images + " --board 9by6 --out x.json", dir.str());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--board"), std::string::npos) << bad.err;
}

// The board rides on the left gripper through 16 stations over the demo table, seen by the demo camera;
// some stations give the robot pose as joint angles (forward kinematics), the others as a 4×4 matrix.
TEST(CalibrateCli, HandEyeFromRobotPosesAndImages) {
  grconv::testing::TempDir dir;
  CameraIntrinsics camera = truth_camera();
  camera.distortion = {};
  IntrinsicsResult ir;
  ir.camera = camera;
  write_intrinsics(dir / "k.json", ir);
  const Chessboard board{7, 5, 0.03};
  const Eigen::Isometry3d base_T_camera = task::demo_base_T_camera();
  Eigen::Isometry3d gripper_T_board = Eigen::Isometry3d::Identity();
  gripper_T_board.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  gripper_T_board.translation() = Eigen::Vector3d(-0.09, -0.06, 0.02);
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);

  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> dx(-0.12, 0.12), dz(0.0, 0.2), tilt(-20 * kDeg, 20 * kDeg), yaw(-1.2, 1.2);
  nlohmann::json stations = nlohmann::json::array();
  int n = 0;
  while (n < 16) {
    Eigen::Isometry3d g = top_down_pose(Eigen::Vector3d(0.62 + dx(rng), 0.15 + dx(rng), -0.12 + dz(rng)), yaw(rng));
    g.linear() = g.linear() * (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    nlohmann::json station;
    if (n % 3 == 0) {  // as joint angles: the robot pose is then the forward kinematics of the IK solution
      const kin::IkResult ik = kin::solve_ik(arm, g, kin::baxter_neutral());
      if (!ik.ok) continue;
      g = kin::forward_kinematics(arm, ik.q);
      station["joints_rad"] = std::vector<double>(ik.q.data(), ik.q.data() + kin::kArmDof);
    } else {
      nlohmann::json m = nlohmann::json::array();
      for (int r = 0; r < 4; ++r) m.push_back({g(r, 0), g(r, 1), g(r, 2), g(r, 3)});
      station["base_T_gripper"] = m;
    }
    const Eigen::Isometry3d camera_T_board = base_T_camera.inverse() * g * gripper_T_board;
    // The whole board, with one square of margin, must be in view.
    bool visible = true;
    for (double bx : {-1.0, double(board.cols)})
      for (double by : {-1.0, double(board.rows)}) {
        const Eigen::Vector3d p = camera_T_board * Eigen::Vector3d(bx * board.square, by * board.square, 0);
        const Eigen::Vector2d uv = project(camera, p);
        visible = visible && p.z() > 0.2 && uv.x() > 2 && uv.y() > 2 && uv.x() < 637 && uv.y() < 477;
      }
    if (!visible) continue;
    const Eigen::AngleAxisd aa(camera_T_board.linear());
    const Eigen::Vector3d rv = aa.axis() * aa.angle(), tv = camera_T_board.translation();
    const std::string name = "station" + std::to_string(n) + ".png";
    cv::imwrite(dir / name,
                render_board(camera, board, cv::Vec3d(rv.x(), rv.y(), rv.z()), cv::Vec3d(tv.x(), tv.y(), tv.z())));
    station["image"] = name;
    stations.push_back(station);
    ++n;
  }
  std::ofstream(dir / "poses.json") << nlohmann::json{{"limb", "left"}, {"stations", stations}}.dump(2);
  const CliRun r = grconv("calibrate hand-eye --poses " + (dir / "poses.json") + " --intrinsics " + (dir / "k.json") +
                              " --board 7x5 --square 0.03 --out " + (dir / "he.json"),
                          dir.str());
  ASSERT_EQ(r.code, 0) << r.err;
  const Eigen::Isometry3d got = read_hand_eye(dir / "he.json");
  const double mm = (got.translation() - base_T_camera.translation()).norm() * 1e3;
  const double deg = Eigen::AngleAxisd(got.linear().transpose() * base_T_camera.linear()).angle() / kDeg;
  std::ifstream f(dir / "he.json");
  nlohmann::json he;
  f >> he;
  std::printf("[ hand-eye cli ] %s: error %.3f mm %.4f deg, residual rms %.3f mm\n",
              he["method"].get<std::string>().c_str(), mm, deg, he["residual"]["rms_mm"].get<double>());
  EXPECT_LE(mm, 2.0);
  EXPECT_LE(deg, 0.2);
  EXPECT_EQ(he["stations"].get<int>(), 16);
  EXPECT_EQ(he["setup"], "eye_to_hand");

  std::ofstream(dir / "bad.json") << R"({"stations": [{"image": "station0.png"}]})";
  const CliRun bad = grconv("calibrate hand-eye --poses " + (dir / "bad.json") + " --intrinsics " + (dir / "k.json") +
                                " --board 7x5 --square 0.03 --out " + (dir / "x.json"),
                            dir.str());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("joints_rad"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace grconv::calib
