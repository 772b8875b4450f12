// grconv calibrate intrinsics | hand-eye: camera intrinsics from chessboard images, and the eye-to-hand
// camera pose from robot poses + chessboard images (calib/intrinsics.hpp, calib/hand_eye.hpp).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "calib/calib_file.hpp"
#include "calib/hand_eye.hpp"
#include "calib/intrinsics.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "grconv/command.hpp"
#include "model/base/error.hpp"

namespace grconv::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BoardArgs {
  std::string board = "9x6";
  double square = 0.025;
  calib::Chessboard parse() const {
    calib::Chessboard b;
    const auto x = board.find('x');
    try {
      if (x == std::string::npos) throw Error("");
      b.cols = std::stoi(board.substr(0, x));
      b.rows = std::stoi(board.substr(x + 1));
    } catch (const std::exception&) {
      throw Error("--board must be COLSxROWS inner corners, e.g. 9x6 (got '" + board + "')");
    }
    b.square = square;
    b.validate();
    return b;
  }
};

void add_board_options(CLI::App* cmd, BoardArgs& b) {
  cmd->add_option("--board", b.board, "Inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", b.square, "Square side in metres")->capture_default_str();
}

cv::Mat load_image(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw Error(path + ": cannot read image");
  return image;
}

// --- intrinsics -------------------------------------------------------------------------------------------

struct IntrinsicsArgs {
  std::string images, out;
  BoardArgs board;
};

void run_intrinsics(const IntrinsicsArgs& a) {
  const calib::Chessboard board = a.board.parse();
  if (!fs::is_directory(a.images)) throw Error(a.images + ": not a folder of images");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(a.images)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff")
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<std::vector<cv::Point2f>> views;
  cv::Size size;
  for (const auto& f : files) {
    const cv::Mat image = load_image(f);
    if (size.area() == 0) size = image.size();
    if (image.size() != size) throw Error(f + ": image size differs from the first image's");
    if (auto corners = calib::detect_chessboard(image, board)) {
      views.push_back(std::move(*corners));
    } else {
      std::fprintf(stderr, "calibrate: %s: board not found, skipped\n", f.c_str());
    }
  }
  std::fprintf(stderr, "calibrate: board found in %zu of %zu images\n", views.size(), files.size());
  const calib::IntrinsicsResult r = calib::calibrate_intrinsics(views, board, size);
  calib::write_intrinsics(a.out, r);
  std::printf("fx %.3f fy %.3f cx %.3f cy %.3f px, distortion [%.5f %.5f %.5f %.5f %.5f], rms %.4f px over %d views\n",
              r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy, r.camera.distortion[0], r.camera.distortion[1],
              r.camera.distortion[2], r.camera.distortion[3], r.camera.distortion[4], r.rms_px, r.views);
}

// --- hand-eye ---------------------------------------------------------------------------------------------

struct HandEyeArgs {
  std::string poses, intrinsics, out, method = "best", camera_id;
  BoardArgs board;
};

Eigen::Isometry3d matrix_pose(const json& m, const std::string& where) {
  if (!m.is_array() || m.size() != 4) throw Error(where + ": base_T_gripper must be a 4×4 array");
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r) {
    if (!m[static_cast<size_t>(r)].is_array() || m[static_cast<size_t>(r)].size() != 4)
      throw Error(where + ": base_T_gripper must be a 4×4 array");
    for (int c = 0; c < 4; ++c) t(r, c) = m[static_cast<size_t>(r)][static_cast<size_t>(c)].get<double>();
  }
  if (!t.allFinite() || (t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw Error(where + ": base_T_gripper is not a rigid transform");
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0)
    throw Error(where + ": base_T_gripper's rotation is not orthonormal");
  Eigen::Isometry3d pose;
  pose.matrix() = t;
  return pose;
}

void run_hand_eye(const HandEyeArgs& a) {
  const calib::Chessboard board = a.board.parse();
  const calib::CameraIntrinsics camera = calib::read_intrinsics(a.intrinsics);
  const calib::HandEyeMethod method = calib::parse_hand_eye_method(a.method);
  std::ifstream in(a.poses);
  if (!in) throw Error(a.poses + ": cannot open");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw Error(a.poses + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("stations") || !j["stations"].is_array())
    throw Error(a.poses + ": expected {\"stations\": [...]}");
  const kin::Limb limb = kin::parse_limb(j.value("limb", "left"));
  const kin::ArmModel arm = kin::baxter_arm(limb, j.value("hand_to_tip_m", kin::kElectricGripperTip));
  const fs::path dir = fs::path(a.poses).parent_path();
  std::vector<calib::HandEyeStation> stations;
  size_t index = 0;
  for (const json& s : j["stations"]) {
    const std::string where = a.poses + ": station " + std::to_string(index++);
    if (!s.is_object() || !s.contains("image") || !s["image"].is_string()) throw Error(where + ": needs \"image\"");
    Eigen::Isometry3d base_T_gripper;
    if (s.contains("joints_rad")) {
      const json& q = s["joints_rad"];
      if (!q.is_array() || q.size() != kin::kArmDof) throw Error(where + ": joints_rad must have 7 numbers");
      kin::JointVector jv;
      for (int i = 0; i < kin::kArmDof; ++i) jv[i] = q[static_cast<size_t>(i)].get<double>();
      if (!jv.allFinite() || !arm.within_limits(jv)) throw Error(where + ": joints_rad outside the joint limits");
      base_T_gripper = kin::forward_kinematics(arm, jv);
    } else if (s.contains("base_T_gripper")) {
      base_T_gripper = matrix_pose(s["base_T_gripper"], where);
    } else {
      throw Error(where + ": needs \"joints_rad\" or \"base_T_gripper\"");
    }
    fs::path image = s["image"].get<std::string>();
    if (image.is_relative()) image = dir / image;
    const auto corners = calib::detect_chessboard(load_image(image.string()), board);
    if (!corners) {
      std::fprintf(stderr, "calibrate: %s: board not found, station skipped\n", image.string().c_str());
      continue;
    }
    stations.push_back({base_T_gripper, calib::board_pose(*corners, board, camera), *corners});
  }
  std::fprintf(stderr, "calibrate: board found at %zu of %zu stations\n", stations.size(), j["stations"].size());
  const int flipped = calib::align_board_orders(stations, board, camera);
  if (flipped > 0) std::fprintf(stderr, "calibrate: %d station(s) saw the board's corners in reverse order\n", flipped);
  const calib::HandEyeResult linear = calib::calibrate_eye_to_hand(stations, method);
  calib::HandEyeResult r = calib::refine_eye_to_hand(stations, board, camera, linear);
  r.camera_id = a.camera_id;
  calib::write_hand_eye(a.out, r);
  const Eigen::Vector3d t = r.base_T_camera.translation();
  const Eigen::Quaterniond q(r.base_T_camera.linear());
  std::printf(
      "camera in base: t (%.4f, %.4f, %.4f) m, q xyzw (%.5f, %.5f, %.5f, %.5f); method %s%s; reprojection "
      "%.3f px; residual rms %.3f mm %.4f deg, max %.3f mm %.4f deg over %d stations\n",
      t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), calib::method_name(r.method).c_str(),
      r.refined ? " + reprojection refinement" : "", r.reprojection_rms_px, r.rms_mm, r.rms_deg, r.max_mm, r.max_deg,
      r.stations);
}

void add_calibrate(CLI::App& root) {
  auto* cmd = root.add_subcommand("calibrate", "Camera intrinsics and eye-to-hand calibration from chessboard images");
  cmd->require_subcommand(1);

  auto ia = std::make_shared<IntrinsicsArgs>();
  auto* intr = cmd->add_subcommand("intrinsics", "Intrinsics from a folder of chessboard images (cv::calibrateCamera)");
  intr->add_option("--images", ia->images, "Folder of board images (png, jpg, bmp, tif)")->required();
  intr->add_option("--out", ia->out, "Output intrinsics JSON")->required();
  add_board_options(intr, ia->board);
  intr->callback([ia] { run_intrinsics(*ia); });

  auto ha = std::make_shared<HandEyeArgs>();
  auto* he = cmd->add_subcommand("hand-eye", "Eye-to-hand camera pose from robot poses and board images");
  he->add_option("--poses", ha->poses,
                 "JSON {\"limb\", \"stations\": [{\"image\", \"joints_rad\": [7] | \"base_T_gripper\": 4×4}]}")
      ->required();
  he->add_option("--intrinsics", ha->intrinsics, "Intrinsics JSON (grconv calibrate intrinsics)")->required();
  he->add_option("--out", ha->out, "Output hand-eye JSON")->required();
  he->add_option("--method", ha->method, "best, tsai, park, horaud, andreff, daniilidis")->capture_default_str();
  he->add_option("--camera-id", ha->camera_id,
                 "The camera's id (its edge node's --camera-id), recorded in the file: grconv-controller then uses "
                 "only that camera's grasps");
  add_board_options(he, ha->board);
  he->callback([ha] { run_hand_eye(*ha); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_calibrate);
}  // namespace grconv::cli
