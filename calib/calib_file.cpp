#include "calib/calib_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include "model/base/json_checked.hpp"
#include "model/base/error.hpp"

namespace grconv::calib {
namespace {

using nlohmann::json;

// A string member, or "" when it is absent or not a string (json::value would throw its own type error).
std::string text(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// An integer member within [lo, hi] (lo ≥ 0). A float, or an integer out of range, is refused here: converting
// it to int would be undefined behaviour.
int integer(const json& j, const char* key, const std::string& path, int lo, int hi) {
  return grconv::json::integer<int>(j, key, path, lo, hi);
}

json read_json(const std::string& path, const char* type) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || text(j, "type") != type) throw Error(path + ": not a " + std::string(type) + " file");
  const auto version = j.find("version");
  if (version == j.end() || !version->is_number_unsigned() || version->get<uint64_t>() != 1)
    throw Error(path + ": unsupported version (this reader takes version 1)");
  return j;
}

void write_json(const std::string& path, const json& j) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write");
  out << j.dump(2) << "\n";
  if (!out) throw Error(path + ": write failed");
}

double number(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key) || !j[key].is_number()) throw Error(path + ": missing number '" + key + "'");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw Error(path + ": '" + key + "' is not finite");
  return v;
}

template <size_t N>
std::array<double, N> numbers(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != N)
    throw Error(path + ": '" + key + "' must be an array of " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    if (!j[key][i].is_number()) throw Error(path + ": '" + key + "' has a non-number");
    out[i] = j[key][i].get<double>();
    if (!std::isfinite(out[i])) throw Error(path + ": '" + key + "' has a non-finite value");
  }
  return out;
}

}  // namespace

void write_intrinsics(const std::string& path, const IntrinsicsResult& r) {
  json j;
  j["type"] = "grconv.camera_intrinsics";
  j["version"] = 1;
  j["width_px"] = r.camera.width;
  j["height_px"] = r.camera.height;
  j["fx_px"] = r.camera.fx;
  j["fy_px"] = r.camera.fy;
  j["cx_px"] = r.camera.cx;
  j["cy_px"] = r.camera.cy;
  j["distortion"] = {{"model", "opencv_k1k2p1p2k3"}, {"coefficients", r.camera.distortion}};
  j["rms_reprojection_px"] = r.rms_px;
  j["views"] = r.views;
  write_json(path, j);
}

namespace {

// The intrinsics members of `j` (an intrinsics file, or one camera of an RGB-D calibration file).
CameraIntrinsics intrinsics_from(const json& j, const std::string& where) {
  CameraIntrinsics k;
  k.width = integer(j, "width_px", where, 1, 1 << 16);
  k.height = integer(j, "height_px", where, 1, 1 << 16);
  k.fx = number(j, "fx_px", where);
  k.fy = number(j, "fy_px", where);
  k.cx = number(j, "cx_px", where);
  k.cy = number(j, "cy_px", where);
  if (j.contains("distortion")) {
    const json& d = j["distortion"];
    if (!d.is_object() || text(d, "model") != "opencv_k1k2p1p2k3")
      throw Error(where + ": distortion model must be opencv_k1k2p1p2k3");
    k.distortion = numbers<5>(d, "coefficients", where);
  }
  try {
    k.validate();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return k;
}

const json& member_object(const json& j, const char* key, const std::string& path) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_object()) throw Error(path + ": missing object '" + key + "'");
  return *it;
}

}  // namespace

CameraIntrinsics read_intrinsics(const std::string& path) {
  return intrinsics_from(read_json(path, "grconv.camera_intrinsics"), path);
}

RgbdCalibration read_rgbd_calibration(const std::string& path) {
  const json j = read_json(path, "grconv.rgbd_calibration");
  RgbdCalibration c;
  c.colour = intrinsics_from(member_object(j, "colour", path), path + ": colour");
  c.depth = intrinsics_from(member_object(j, "depth", path), path + ": depth");
  const json& e = member_object(j, "depth_to_colour", path);
  const std::string where = path + ": depth_to_colour";
  const auto r = numbers<9>(e, "rotation", where);
  const auto t = numbers<3>(e, "translation_m", where);
  Eigen::Matrix3d R;
  R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  // A transposed or mistyped matrix is caught here rather than as a silently misaligned depth image.
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
    throw Error(where + ": 'rotation' is not a rotation matrix (orthonormal, determinant +1)");
  c.colour_T_depth.linear() = R;
  c.colour_T_depth.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  if (c.colour_T_depth.translation().norm() > 1.0)
    throw Error(where + ": 'translation_m' is over 1 m: not the baseline of one camera (millimetres given?)");
  return c;
}

namespace {

json hand_eye_json(const HandEyeResult& r) {
  const Eigen::Isometry3d& t = r.base_T_camera;
  const Eigen::Quaterniond q(t.linear());
  json j;
  j["type"] = "grconv.hand_eye";
  j["version"] = 1;
  j["setup"] = "eye_to_hand";
  j["parent_frame"] = "base";
  j["child_frame"] = "camera";
  j["translation_m"] = {t.translation().x(), t.translation().y(), t.translation().z()};
  j["rotation_xyzw"] = {q.x(), q.y(), q.z(), q.w()};
  json m = json::array();
  for (int r_ = 0; r_ < 4; ++r_) m.push_back({t(r_, 0), t(r_, 1), t(r_, 2), t(r_, 3)});
  j["matrix"] = m;
  j["residual"] = {{"rms_mm", r.rms_mm}, {"max_mm", r.max_mm}, {"rms_deg", r.rms_deg}, {"max_deg", r.max_deg}};
  j["method"] = method_name(r.method);
  j["refined"] = r.refined;
  if (r.reprojection_rms_px >= 0) j["reprojection_rms_px"] = r.reprojection_rms_px;
  j["stations"] = r.stations;
  if (!r.camera_id.empty()) j["camera_id"] = r.camera_id;
  return j;
}

}  // namespace

void write_hand_eye(const std::string& path, const HandEyeResult& r) { write_json(path, hand_eye_json(r)); }

void write_hand_eye(const std::string& path, const HandEyeResult& r, const std::string& extra_members) {
  json j = hand_eye_json(r);
  const json extra = json::parse(extra_members, nullptr, false);
  if (!extra.is_object()) throw Error(path + ": the extra hand-eye members are not a JSON object");
  for (const auto& [key, value] : extra.items()) {
    if (j.contains(key)) throw Error(path + ": extra member '" + key + "' repeats a hand-eye field");
    j[key] = value;
  }
  write_json(path, j);
}

Eigen::Isometry3d read_hand_eye(const std::string& path) {
  const json j = read_json(path, "grconv.hand_eye");
  if (text(j, "setup") != "eye_to_hand") throw Error(path + ": setup must be eye_to_hand");
  const auto t = numbers<3>(j, "translation_m", path);
  const auto q = numbers<4>(j, "rotation_xyzw", path);
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (std::abs(quat.norm() - 1.0) > 1e-6) throw Error(path + ": rotation_xyzw is not a unit quaternion");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = quat.toRotationMatrix();
  pose.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return pose;
}

std::string read_hand_eye_camera_id(const std::string& path) {
  const json j = read_json(path, "grconv.hand_eye");
  const auto it = j.find("camera_id");
  if (it == j.end()) return {};
  constexpr size_t kMaxCameraId = 64;  // GraspArray.camera_id's bound (drivers/dds/idl)
  if (!it->is_string() || it->get<std::string>().empty() || it->get<std::string>().size() > kMaxCameraId)
    throw Error(path + ": 'camera_id' must be a string of 1 to 64 bytes");
  return it->get<std::string>();
}

}  // namespace grconv::calib
