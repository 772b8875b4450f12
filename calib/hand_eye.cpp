#include "calib/hand_eye.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "model/base/error.hpp"

namespace grconv::calib {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

cv::HandEyeCalibrationMethod to_cv(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::tsai: return cv::CALIB_HAND_EYE_TSAI;
    case HandEyeMethod::park: return cv::CALIB_HAND_EYE_PARK;
    case HandEyeMethod::horaud: return cv::CALIB_HAND_EYE_HORAUD;
    case HandEyeMethod::andreff: return cv::CALIB_HAND_EYE_ANDREFF;
    case HandEyeMethod::daniilidis: return cv::CALIB_HAND_EYE_DANIILIDIS;
    case HandEyeMethod::best: break;
  }
  throw Error("hand-eye: 'best' is not a single OpenCV method");
}

void split(const Eigen::Isometry3d& t, cv::Mat& r, cv::Mat& tr) {
  const Eigen::Matrix3d rot = t.linear();
  const Eigen::Vector3d v = t.translation();
  cv::eigen2cv(rot, r);
  cv::eigen2cv(v, tr);
}

HandEyeResult solve_with(const std::vector<HandEyeStation>& stations, HandEyeMethod method) {
  // Eye-to-hand: pass gripper ← base (the inverted robot poses) where OpenCV expects gripper → base; the
  // "camera → gripper" it returns is then camera → base, i.e. base_T_camera.
  std::vector<cv::Mat> r_robot, t_robot, r_board, t_board;
  for (const auto& s : stations) {
    // Fresh Mats each time: cv::Mat shares its buffer, so reusing one would overwrite what was pushed.
    cv::Mat rr, tr, rb, tb;
    split(s.base_T_gripper.inverse(), rr, tr);
    split(s.camera_T_board, rb, tb);
    r_robot.push_back(rr);
    t_robot.push_back(tr);
    r_board.push_back(rb);
    t_board.push_back(tb);
  }
  cv::Mat r_out, t_out;
  try {
    cv::calibrateHandEye(r_robot, t_robot, r_board, t_board, r_out, t_out, to_cv(method));
  } catch (const cv::Exception& e) {
    throw Error("hand-eye (" + method_name(method) + "): " + e.err);
  }
  if (!cv::checkRange(r_out) || !cv::checkRange(t_out))
    throw Error("hand-eye (" + method_name(method) + "): no finite solution");
  HandEyeResult result;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(r_out, r);
  cv::cv2eigen(t_out, t);
  // Re-orthonormalise: the solvers return a rotation to working precision only.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r = svd.matrixU() * svd.matrixV().transpose();
  result.base_T_camera.linear() = r;
  result.base_T_camera.translation() = t;
  result.method = method;
  hand_eye_residual(stations, result);
  return result;
}

}  // namespace

std::string method_name(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::best: return "best";
    case HandEyeMethod::tsai: return "tsai";
    case HandEyeMethod::park: return "park";
    case HandEyeMethod::horaud: return "horaud";
    case HandEyeMethod::andreff: return "andreff";
    case HandEyeMethod::daniilidis: return "daniilidis";
  }
  return "?";
}

HandEyeMethod parse_hand_eye_method(const std::string& name) {
  for (HandEyeMethod m : {HandEyeMethod::best, HandEyeMethod::tsai, HandEyeMethod::park, HandEyeMethod::horaud,
                          HandEyeMethod::andreff, HandEyeMethod::daniilidis})
    if (method_name(m) == name) return m;
  throw Error("unknown hand-eye method '" + name + "' (best, tsai, park, horaud, andreff, daniilidis)");
}

void hand_eye_residual(const std::vector<HandEyeStation>& stations, HandEyeResult& result) {
  const size_t n = stations.size();
  if (n == 0) throw Error("hand-eye: no stations");
  // Board on the gripper as each station sees it; the estimate is their mean (quaternions sign-aligned).
  std::vector<Eigen::Isometry3d> mounts;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  for (const auto& s : stations) {
    const Eigen::Isometry3d m = s.base_T_gripper.inverse() * result.base_T_camera * s.camera_T_board;
    mounts.push_back(m);
    t_sum += m.translation();
    Eigen::Vector4d q = Eigen::Quaterniond(m.linear()).coeffs();
    if (!mounts.empty() && q.dot(Eigen::Quaterniond(mounts.front().linear()).coeffs()) < 0) q = -q;
    q_sum += q;
  }
  result.gripper_T_board.setIdentity();
  result.gripper_T_board.linear() = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  result.gripper_T_board.translation() = t_sum / static_cast<double>(n);
  double sum_mm2 = 0, sum_deg2 = 0;
  result.max_mm = result.max_deg = 0;
  for (const auto& s : stations) {
    const Eigen::Isometry3d via_camera = result.base_T_camera * s.camera_T_board;
    const Eigen::Isometry3d via_robot = s.base_T_gripper * result.gripper_T_board;
    const double mm = (via_camera.translation() - via_robot.translation()).norm() * 1e3;
    const double deg = Eigen::AngleAxisd(via_camera.linear().transpose() * via_robot.linear()).angle() * kRadToDeg;
    sum_mm2 += mm * mm;
    sum_deg2 += deg * deg;
    result.max_mm = std::max(result.max_mm, mm);
    result.max_deg = std::max(result.max_deg, deg);
  }
  result.rms_mm = std::sqrt(sum_mm2 / static_cast<double>(n));
  result.rms_deg = std::sqrt(sum_deg2 / static_cast<double>(n));
  result.stations = static_cast<int>(n);
}

HandEyeResult calibrate_eye_to_hand(const std::vector<HandEyeStation>& stations, HandEyeMethod method) {
  if (stations.size() < 3) throw Error("hand-eye: need at least 3 stations, got " + std::to_string(stations.size()));
  for (size_t i = 0; i < stations.size(); ++i) {
    if (!stations[i].base_T_gripper.matrix().allFinite() || !stations[i].camera_T_board.matrix().allFinite())
      throw Error("hand-eye: station " + std::to_string(i) + " has a non-finite pose");
  }
  if (method != HandEyeMethod::best) return solve_with(stations, method);
  HandEyeResult best;
  double best_score = std::numeric_limits<double>::infinity();
  for (HandEyeMethod m : {HandEyeMethod::tsai, HandEyeMethod::park, HandEyeMethod::horaud, HandEyeMethod::andreff,
                          HandEyeMethod::daniilidis}) {
    HandEyeResult r;
    try {
      r = solve_with(stations, m);
    } catch (const Error&) {
      continue;  // a method that breaks down on these motions (e.g. a degenerate rotation) is skipped
    }
    // 1 mm of position residual weighs as much as 1° of orientation residual.
    const double score = r.rms_mm + r.rms_deg;
    if (std::isfinite(score) && score < best_score) {
      best = r;
      best_score = score;
    }
  }
  if (!std::isfinite(best_score)) throw Error("hand-eye: no method produced a finite solution");
  return best;
}

namespace {

// X · exp(δ): a small right-multiplied update (rotation vector, translation).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& x, const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Isometry3d u = Eigen::Isometry3d::Identity();
  const double angle = d.head<3>().norm();
  if (angle > 0) u.linear() = Eigen::AngleAxisd(angle, d.head<3>() / angle).toRotationMatrix();
  u.translation() = d.tail<3>();
  return x * u;
}

struct Reprojection {
  const std::vector<HandEyeStation>& stations;
  const std::vector<Eigen::Vector3d>& model;
  const CameraIntrinsics& camera;

  size_t size() const { return stations.size() * model.size() * 2; }
  // Residuals (px) for base_T_camera = X, gripper_T_board = Y; false when a corner falls behind the camera.
  bool operator()(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y, Eigen::VectorXd& r) const {
    r.resize(static_cast<Eigen::Index>(size()));
    const Eigen::Isometry3d x_inv = x.inverse();
    Eigen::Index k = 0;
    for (const auto& s : stations) {
      const Eigen::Isometry3d camera_T_board = x_inv * s.base_T_gripper * y;
      for (size_t j = 0; j < model.size(); ++j) {
        const Eigen::Vector3d p = camera_T_board * model[j];
        if (!(p.z() > 1e-6)) return false;
        const Eigen::Vector2d uv = project(camera, p);
        r[k++] = uv.x() - s.corners[j].x;
        r[k++] = uv.y() - s.corners[j].y;
      }
    }
    return true;
  }
};

}  // namespace

HandEyeResult refine_eye_to_hand(const std::vector<HandEyeStation>& stations, const Chessboard& board,
                                 const CameraIntrinsics& camera, const HandEyeResult& initial) {
  const std::vector<cv::Point3f> pts = board_points(board);
  camera.validate();
  if (stations.size() < 3) throw Error("hand-eye refinement: need at least 3 stations");
  for (size_t i = 0; i < stations.size(); ++i)
    if (stations[i].corners.size() != pts.size())
      throw Error("hand-eye refinement: station " + std::to_string(i) + " has " +
                  std::to_string(stations[i].corners.size()) + " corners, the board has " + std::to_string(pts.size()));
  std::vector<Eigen::Vector3d> model;
  for (const auto& p : pts) model.emplace_back(p.x, p.y, p.z);
  const Reprojection f{stations, model, camera};

  Eigen::Isometry3d x = initial.base_T_camera, y = initial.gripper_T_board;
  Eigen::VectorXd r, r_try, r_h;
  if (!f(x, y, r)) return initial;
  double cost = r.squaredNorm();
  const double initial_cost = cost;
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(f.size()), 12);
  double lambda = 1e-3;
  constexpr double h = 1e-7;
  for (int it = 0; it < 50; ++it) {
    for (int p = 0; p < 12; ++p) {  // forward differences: 12 parameters, cheap residuals
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[p % 6] = h;
      const bool ok = p < 6 ? f(perturbed(x, d), y, r_h) : f(x, perturbed(y, d), r_h);
      if (!ok) return initial;
      jac.col(p) = (r_h - r) / h;
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * r;
    bool improved = false;
    while (lambda < 1e8) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() *= 1.0 + lambda;
      const Eigen::VectorXd step = -a.ldlt().solve(jtr);
      const Eigen::Isometry3d x_try = perturbed(x, step.head<6>()), y_try = perturbed(y, step.tail<6>());
      if (f(x_try, y_try, r_try) && r_try.squaredNorm() < cost) {
        const double gain = cost - r_try.squaredNorm();
        x = x_try;
        y = y_try;
        r = r_try;
        cost = r.squaredNorm();
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-12 * cost) it = 1000;  // converged
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;
  }
  HandEyeResult out = initial;
  if (cost < initial_cost) {
    out.base_T_camera = x;
    hand_eye_residual(stations, out);
    out.gripper_T_board = y;  // the refined mount, not the residual's average
    out.refined = true;
  }
  out.reprojection_rms_px = std::sqrt(std::min(cost, initial_cost) / static_cast<double>(f.size() / 2));
  return out;
}

int align_board_orders(std::vector<HandEyeStation>& stations, const Chessboard& board, const CameraIntrinsics& camera) {
  auto angle = [](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle();
  };
  int flipped = 0;
  for (size_t j = 1; j < stations.size(); ++j) {
    HandEyeStation& s = stations[j];
    if (s.corners.empty()) throw Error("board order: station " + std::to_string(j) + " has no corners");
    std::vector<cv::Point2f> reversed(s.corners.rbegin(), s.corners.rend());
    const Eigen::Isometry3d alt = board_pose(reversed, board, camera);
    double keep = 0, flip = 0;
    for (size_t i = 0; i < j; ++i) {
      const double robot = angle(stations[i].base_T_gripper.linear(), s.base_T_gripper.linear());
      keep += std::abs(angle(stations[i].camera_T_board.linear(), s.camera_T_board.linear()) - robot);
      flip += std::abs(angle(stations[i].camera_T_board.linear(), alt.linear()) - robot);
    }
    if (flip < keep) {
      s.corners = std::move(reversed);
      s.camera_T_board = alt;
      ++flipped;
    }
  }
  return flipped;
}

Eigen::Isometry3d board_pose(const std::vector<cv::Point2f>& corners, const Chessboard& board,
                             const CameraIntrinsics& camera) {
  const std::vector<cv::Point3f> model = board_points(board);
  if (corners.size() != model.size())
    throw Error("board pose: " + std::to_string(corners.size()) + " corners for a board of " +
                std::to_string(model.size()));
  camera.validate();
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Matx<double, 1, 5> dist(camera.distortion.data());
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(model, corners, k, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
    throw Error("board pose: solvePnP failed");
  cv::Mat rmat;
  cv::Rodrigues(rvec, rmat);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(rmat, r);
  cv::cv2eigen(tvec, t);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = t;
  return pose;
}

}  // namespace grconv::calib
