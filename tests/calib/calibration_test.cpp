// Camera intrinsics and eye-to-hand calibration on synthetic views of a known camera.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "calib/calib_file.hpp"
#include "calib/camera.hpp"
#include "calib/frames.hpp"
#include "calib/hand_eye.hpp"
#include "calib/intrinsics.hpp"
#include "calib/task/demo_scene.hpp"
#include "model/base/error.hpp"
#include "synthetic_views.hpp"
#include "common/shared_data.hpp"

namespace grconv::calib {
namespace {

using namespace synthetic;

// Acceptance: intrinsics from noisy synthetic corner observations (σ = 0.3 px) within 0.5 % in focal
// length; the principal point and the radial distortion come back too.
TEST(Intrinsics, RecoversSyntheticCameraUnderPixelNoise) {
  const CameraIntrinsics truth = truth_camera();
  const Chessboard board{9, 6, 0.025};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<std::vector<cv::Point2f>> views;
  while (views.size() < 25) {
    cv::Vec3d rvec, tvec;
    std::vector<cv::Point2f> px;
    if (!random_board_view(truth, board, rng, rvec, tvec, px)) continue;
    for (auto& p : px) p += cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng)));
    views.push_back(px);
  }
  const IntrinsicsResult r = calibrate_intrinsics(views, board, {truth.width, truth.height});
  std::printf("[ intrinsics ] fx %.2f (truth %.1f), fy %.2f (%.1f), cx %.2f, cy %.2f, k1 %.4f, rms %.3f px\n",
              r.camera.fx, truth.fx, r.camera.fy, truth.fy, r.camera.cx, r.camera.cy, r.camera.distortion[0], r.rms_px);
  EXPECT_LT(std::abs(r.camera.fx - truth.fx) / truth.fx, 0.005);
  EXPECT_LT(std::abs(r.camera.fy - truth.fy) / truth.fy, 0.005);
  EXPECT_LT(std::abs(r.camera.cx - truth.cx), 3.0);
  EXPECT_LT(std::abs(r.camera.cy - truth.cy), 3.0);
  EXPECT_NEAR(r.camera.distortion[0], truth.distortion[0], 0.02);
  EXPECT_NEAR(r.rms_px, 0.3 * std::sqrt(2.0), 0.1);  // the residual is the noise we added
  EXPECT_EQ(r.views, 25);
  EXPECT_EQ(r.view_rms_px.size(), 25u);
}

// The same on rendered images: detection, sub-pixel refinement and calibration end to end.
TEST(Intrinsics, DetectsAndCalibratesFromRenderedImages) {
  CameraIntrinsics truth = truth_camera();
  truth.distortion = {};  // warpPerspective renders an ideal pinhole
  const Chessboard board{9, 6, 0.025};
  std::mt19937_64 rng(2);
  std::vector<std::vector<cv::Point2f>> views;
  double err_sum = 0;
  int err_n = 0, attempts = 0;
  while (views.size() < 12 && attempts++ < 200) {
    cv::Vec3d rvec, tvec;
    std::vector<cv::Point2f> px;
    if (!random_board_view(truth, board, rng, rvec, tvec, px)) continue;
    const cv::Mat image = render_board(truth, board, rvec, tvec);
    const auto corners = detect_chessboard(image, board);
    if (!corners) continue;
    // OpenCV may order the corners from either end of a symmetric-looking board: match the truth order.
    std::vector<cv::Point2f> c = *corners;
    if (cv::norm(c.front() - px.front()) > cv::norm(c.back() - px.front())) std::reverse(c.begin(), c.end());
    for (size_t i = 0; i < c.size(); ++i) {
      err_sum += cv::norm(c[i] - px[i]);
      ++err_n;
    }
    views.push_back(c);
  }
  ASSERT_EQ(views.size(), 12u) << "too few boards detected";
  const double mean_err = err_sum / err_n;
  EXPECT_LT(mean_err, 0.25) << "corner detection error (px)";
  IntrinsicsOptions opt;
  const IntrinsicsResult r = calibrate_intrinsics(views, board, {truth.width, truth.height}, opt);
  std::printf("[ rendered ] corner error %.3f px; fx %.2f fy %.2f (truth %.1f %.1f), rms %.3f px\n", mean_err,
              r.camera.fx, r.camera.fy, truth.fx, truth.fy, r.rms_px);
  EXPECT_LT(std::abs(r.camera.fx - truth.fx) / truth.fx, 0.005);
  EXPECT_LT(std::abs(r.camera.fy - truth.fy) / truth.fy, 0.005);
  // No board in a blank image.
  EXPECT_FALSE(detect_chessboard(cv::Mat(480, 640, CV_8U, cv::Scalar(128)), board));
}

TEST(Intrinsics, RejectsBadInput) {
  const Chessboard board{9, 6, 0.025};
  EXPECT_THROW(calibrate_intrinsics({}, board, {640, 480}), std::exception);
  std::vector<std::vector<cv::Point2f>> short_views(3, std::vector<cv::Point2f>(10));
  EXPECT_THROW(calibrate_intrinsics(short_views, board, {640, 480}), std::exception);
  EXPECT_THROW(board_points(Chessboard{1, 6, 0.025}), std::exception);
  EXPECT_THROW(board_points(Chessboard{9, 6, -1.0}), std::exception);
  EXPECT_THROW(detect_chessboard(cv::Mat(), board), std::exception);
  EXPECT_THROW(detect_chessboard(cv::Mat(10, 10, CV_32F), board), std::exception);
}

TEST(Camera, ProjectAndDeprojectAreInverse) {
  const CameraIntrinsics k = truth_camera();
  for (double u : {10.0, 320.0, 600.0}) {
    for (double v : {20.0, 240.0, 470.0}) {
      const Eigen::Vector3d p = deproject(k, u, v, 0.7);
      EXPECT_DOUBLE_EQ(p.z(), 0.7);
      const Eigen::Vector2d uv = project(k, p);
      EXPECT_NEAR(uv.x(), u, 1e-6);
      EXPECT_NEAR(uv.y(), v, 1e-6);
    }
  }
  // Without distortion it is the plain pinhole.
  CameraIntrinsics ideal = k;
  ideal.distortion = {};
  const Eigen::Vector3d p = deproject(ideal, 400, 300, 2.0);
  EXPECT_NEAR(p.x(), (400 - k.cx) * 2.0 / k.fx, 1e-12);
  EXPECT_NEAR(p.y(), (300 - k.cy) * 2.0 / k.fy, 1e-12);
  EXPECT_THROW(deproject(k, 1, 1, 0.0), std::exception);
  EXPECT_THROW(deproject(k, 1, 1, std::nan("")), std::exception);
  EXPECT_THROW(project(k, Eigen::Vector3d(0, 0, -1)), std::exception);
}

// Eye-to-hand stations: the board rides on the gripper over the demo table, seen by the demo camera.
struct HandEyeScene {
  CameraIntrinsics camera = truth_camera();
  Chessboard board{9, 6, 0.03};
  Eigen::Isometry3d base_T_camera = task::demo_base_T_camera();
  Eigen::Isometry3d gripper_T_board;
  HandEyeScene() {
    gripper_T_board = Eigen::Isometry3d::Identity();
    // Board face up under a downward-pointing gripper (board z = −tool z), offset as a bracket would be.
    gripper_T_board.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
    gripper_T_board.translation() = Eigen::Vector3d(-0.06, -0.04, 0.03);
  }
};

std::vector<HandEyeStation> make_stations(const HandEyeScene& s, int count, double pixel_noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dx(-0.15, 0.15), dz(0.0, 0.25), tilt(-25 * kDeg, 25 * kDeg),
      yaw(-std::numbers::pi / 4, std::numbers::pi / 4);
  std::normal_distribution<double> noise(0.0, pixel_noise);
  const std::vector<cv::Point3f> model = board_points(s.board);
  std::vector<HandEyeStation> stations;
  while (static_cast<int>(stations.size()) < count) {
    Eigen::Isometry3d g = top_down_pose(Eigen::Vector3d(0.65 + dx(rng), 0.15 + dx(rng), -0.15 + dz(rng)), yaw(rng));
    g.linear() = g.linear() * (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    const Eigen::Isometry3d camera_T_board = s.base_T_camera.inverse() * g * s.gripper_T_board;
    std::vector<cv::Point2f> px;
    bool visible = true;
    for (const auto& m : model) {
      const Eigen::Vector3d p = camera_T_board * Eigen::Vector3d(m.x, m.y, m.z);
      if (p.z() <= 0.1) visible = false;
      if (!visible) break;
      const Eigen::Vector2d uv = project(s.camera, p);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > s.camera.width - 1 || uv.y() > s.camera.height - 1) visible = false;
      px.emplace_back(static_cast<float>(uv.x() + noise(rng)), static_cast<float>(uv.y() + noise(rng)));
    }
    if (!visible) continue;
    stations.push_back({g, board_pose(px, s.board, s.camera), px});
  }
  return stations;
}

// Acceptance: camera → base within 2 mm and 0.2° from 20 stations under 0.3 px corner noise.
TEST(HandEye, RecoversCameraPoseUnderPixelNoise) {
  const HandEyeScene scene;
  const auto stations = make_stations(scene, 20, 0.3, 4);
  auto error = [&](const HandEyeResult& r, double& mm, double& deg) {
    mm = (r.base_T_camera.translation() - scene.base_T_camera.translation()).norm() * 1e3;
    deg = Eigen::AngleAxisd(r.base_T_camera.linear().transpose() * scene.base_T_camera.linear()).angle() / kDeg;
  };
  const HandEyeResult linear = calibrate_eye_to_hand(stations);
  const HandEyeResult r = refine_eye_to_hand(stations, scene.board, scene.camera, linear);
  double mm0, deg0, mm, deg;
  error(linear, mm0, deg0);
  error(r, mm, deg);
  std::printf(
      "[ hand-eye ] %s: error %.3f mm %.4f deg; refined: %.3f mm %.4f deg, reprojection %.3f px; "
      "residual rms %.3f mm %.4f deg (max %.3f mm)\n",
      method_name(r.method).c_str(), mm0, deg0, mm, deg, r.reprojection_rms_px, r.rms_mm, r.rms_deg, r.max_mm);
  EXPECT_LE(mm, 2.0);
  EXPECT_LE(deg, 0.2);
  EXPECT_TRUE(r.refined);
  EXPECT_NEAR(r.reprojection_rms_px, 0.3 * std::sqrt(2.0), 0.1);  // down to the pixel noise we added
  EXPECT_LE(mm, mm0 + 0.1);                                       // the refinement does not make it worse
  EXPECT_LE(mm0, 5.0);                                            // and the linear solution alone is close
  EXPECT_LE(deg0, 0.5);
  EXPECT_EQ(r.stations, 20);
  EXPECT_GT(r.rms_mm, 0.0);  // noise leaves a residual, and it is reported
  EXPECT_LT(r.rms_mm, 3.0);
  // The board mount comes out too.
  EXPECT_LT((r.gripper_T_board.translation() - scene.gripper_T_board.translation()).norm(), 3e-3);

  // Every method on noiseless stations is exact.
  const auto exact = make_stations(scene, 10, 0.0, 5);
  for (HandEyeMethod m : {HandEyeMethod::tsai, HandEyeMethod::park, HandEyeMethod::horaud, HandEyeMethod::daniilidis}) {
    const HandEyeResult e = calibrate_eye_to_hand(exact, m);
    EXPECT_LT((e.base_T_camera.translation() - scene.base_T_camera.translation()).norm(), 1e-4) << method_name(m);
    EXPECT_LT(e.rms_mm, 0.1) << method_name(m);
  }
}

TEST(HandEye, AWrongCameraPoseShowsInTheResidual) {
  const HandEyeScene scene;
  const auto stations = make_stations(scene, 10, 0.0, 6);
  HandEyeResult r;
  r.base_T_camera = scene.base_T_camera;
  hand_eye_residual(stations, r);
  EXPECT_LT(r.max_mm, 0.1);
  r.base_T_camera.translation().x() += 0.01;  // 1 cm off: the stations disagree by centimetres
  r.base_T_camera.linear() = r.base_T_camera.linear() * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY());
  hand_eye_residual(stations, r);
  EXPECT_GT(r.max_mm, 3.0);
}

// Stations whose detector returned the corners from the other end: the board frame turns by π and hand-eye
// fails until align_board_orders puts them back.
TEST(HandEye, AlignsReversedCornerOrders) {
  const HandEyeScene scene;
  auto stations = make_stations(scene, 12, 0.1, 8);
  int reversed = 0;
  for (size_t i = 0; i < stations.size(); i += 3) {
    std::reverse(stations[i].corners.begin(), stations[i].corners.end());
    stations[i].camera_T_board = board_pose(stations[i].corners, scene.board, scene.camera);
    reversed += i > 0;
  }
  const HandEyeResult broken = calibrate_eye_to_hand(stations);
  EXPECT_GT(broken.rms_mm, 10.0);  // inconsistent board frames
  // Station 0 was reversed too: the others are aligned to it, so all but the reversed ones flip back.
  const int flipped = align_board_orders(stations, scene.board, scene.camera);
  EXPECT_EQ(flipped, static_cast<int>(stations.size()) - 1 - reversed);
  const HandEyeResult r = refine_eye_to_hand(stations, scene.board, scene.camera, calibrate_eye_to_hand(stations));
  EXPECT_LT((r.base_T_camera.translation() - scene.base_T_camera.translation()).norm(), 1e-3);
  EXPECT_LT(r.rms_mm, 1.0);
}

TEST(HandEye, RejectsBadInput) {
  const HandEyeScene scene;
  auto stations = make_stations(scene, 3, 0.0, 7);
  stations.pop_back();
  EXPECT_THROW(calibrate_eye_to_hand(stations), std::exception);
  stations = make_stations(scene, 4, 0.0, 7);
  stations[1].camera_T_board.translation().x() = std::nan("");
  EXPECT_THROW(calibrate_eye_to_hand(stations), std::exception);
  EXPECT_THROW(parse_hand_eye_method("magic"), std::exception);
  EXPECT_THROW(board_pose(std::vector<cv::Point2f>(3), scene.board, scene.camera), std::exception);
}

TEST(CalibFiles, RoundTripAndRejectMalformedFiles) {
  testing::TempDir dir;
  IntrinsicsResult ir;
  ir.camera = truth_camera();
  ir.rms_px = 0.21;
  ir.views = 12;
  write_intrinsics(dir / "k.json", ir);
  const CameraIntrinsics k = read_intrinsics(dir / "k.json");
  EXPECT_EQ(k.width, 640);
  EXPECT_DOUBLE_EQ(k.fx, 615.0);
  EXPECT_DOUBLE_EQ(k.cy, 237.0);
  EXPECT_DOUBLE_EQ(k.distortion[0], -0.04);

  HandEyeResult hr;
  hr.base_T_camera = task::demo_base_T_camera();
  hr.rms_mm = 0.7;
  write_hand_eye(dir / "he.json", hr);
  const Eigen::Isometry3d t = read_hand_eye(dir / "he.json");
  EXPECT_LT((t.matrix() - hr.base_T_camera.matrix()).norm(), 1e-9);
  EXPECT_EQ(read_hand_eye_camera_id(dir / "he.json"), "") << "a file without a camera id";
  hr.camera_id = "camA";
  write_hand_eye(dir / "he_cam.json", hr);
  EXPECT_EQ(read_hand_eye_camera_id(dir / "he_cam.json"), "camA");
  EXPECT_LT((read_hand_eye(dir / "he_cam.json").matrix() - hr.base_T_camera.matrix()).norm(), 1e-9);

  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  EXPECT_THROW(read_intrinsics(dir / "missing.json"), std::exception);
  EXPECT_THROW(read_intrinsics(write("bad.json", "{not json")), std::exception);
  EXPECT_THROW(read_intrinsics(write("type.json", R"({"type": "grconv.hand_eye", "version": 1})")), std::exception);
  EXPECT_THROW(read_intrinsics(write("neg.json", R"({"type": "grconv.camera_intrinsics", "version": 1,
      "width_px": 640, "height_px": 480, "fx_px": -1, "fy_px": 600, "cx_px": 320, "cy_px": 240})")),
               std::exception);
  EXPECT_THROW(read_hand_eye(write("q.json", R"({"type": "grconv.hand_eye", "version": 1, "setup": "eye_to_hand",
      "translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 2]})")),
               std::exception);
  EXPECT_THROW(read_hand_eye(write("t.json", R"({"type": "grconv.hand_eye", "version": 1, "setup": "eye_to_hand",
      "translation_m": [0, 0], "rotation_xyzw": [0, 0, 0, 1]})")),
               std::exception);
  for (const std::string& id : {std::string("7"), std::string(R"("")"), "\"" + std::string(65, 'c') + "\""})
    EXPECT_THROW(read_hand_eye_camera_id(
                     write("id.json", R"({"type": "grconv.hand_eye", "version": 1, "setup": "eye_to_hand",
      "translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 1], "camera_id": )" +
                                          id + "}")),
                 Error)
        << id;
  // Members of the wrong JSON type or range are grconv::Error, never a json exception or a UB conversion (the
  // first was found by fuzz_calib_files: a version of 1.1e53 converted to int).
  const std::string good_k = R"("fx_px": 600, "fy_px": 600, "cx_px": 320, "cy_px": 240)";
  for (const std::string& members :
       {std::string(
            R"("version": 111111111111111111111111111111111111111111111111111111, "width_px": 640, "height_px": 480)"),
        std::string(R"("version": "1", "width_px": 640, "height_px": 480)"),
        std::string(R"("version": 1.0, "width_px": 640, "height_px": 480)"),
        std::string(R"("version": 1, "width_px": 1e300, "height_px": 480)"),
        std::string(R"("version": 1, "width_px": 640.5, "height_px": 480)"),
        std::string(R"("version": 1, "width_px": 640, "height_px": -480)"),
        std::string(R"("version": 1, "width_px": 640, "height_px": 4294967776)"),
        std::string(R"("version": 1, "width_px": 640, "height_px": 480, "distortion": {"model": 5})")}) {
    SCOPED_TRACE(members);
    EXPECT_THROW(read_intrinsics(
                     write("k_bad.json", R"({"type": "grconv.camera_intrinsics", )" + members + ", " + good_k + "}")),
                 grconv::Error);
  }
  EXPECT_THROW(read_intrinsics(write("type_num.json", R"({"type": 7, "version": 1})")), grconv::Error);
  EXPECT_THROW(read_hand_eye(write("setup_num.json", R"({"type": "grconv.hand_eye", "version": 1, "setup": 3,
      "translation_m": [0, 0, 0], "rotation_xyzw": [0, 0, 0, 1]})")),
               grconv::Error);
  // The same members written well are read.
  const CameraIntrinsics ok = read_intrinsics(
      write("k_ok.json", R"({"type": "grconv.camera_intrinsics", "version": 1, "width_px": 640, "height_px": 480, )" +
                             good_k + "}"));
  EXPECT_EQ(ok.width, 640);
  EXPECT_EQ(ok.height, 480);
}

}  // namespace
}  // namespace grconv::calib
