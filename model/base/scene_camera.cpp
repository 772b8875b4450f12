#include "model/base/scene_camera.hpp"

#include <cmath>
#include <fstream>
#include <numbers>

#include <Eigen/Geometry>

#include "model/base/json_checked.hpp"
#include "model/base/error.hpp"
#include "model/base/tensor_limits.hpp"

namespace grconv::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j.at(key).is_number()) throw Error(std::string("camera.json: missing number '") + key + "'");
  return j.at(key).get<double>();
}

// Keys added after the first camera files: absent means the value those files were made with.
double optional_number(const nlohmann::json& j, const char* key, double absent) {
  return j.contains(key) ? number(j, key) : absent;
}

DepthKind depth_kind_from_json(const nlohmann::json& j) {
  if (!j.contains("depth_kind")) return DepthKind::camera_z;
  const auto& v = j.at("depth_kind");
  if (v == "camera_z") return DepthKind::camera_z;
  if (v == "range") return DepthKind::range;
  throw Error("camera.json: 'depth_kind' must be \"camera_z\" or \"range\"");
}

}  // namespace

const char* depth_kind_name(DepthKind kind) { return kind == DepthKind::range ? "range" : "camera_z"; }

SceneCamera cornell_scene_camera() {
  SceneCamera c;
  c.fx = c.fy = 575.0;
  c.pose.height_m = 0.663;
  c.pose.tilt_deg = 55.4;
  c.pose.roll_deg = -6.8;
  c.depth_kind = DepthKind::range;
  return c;
}

Eigen::Matrix4d SceneCamera::world_from_camera() const {
  const double t = pose.tilt_deg * kDeg;
  const Eigen::Vector3d z_axis(0.0, std::sin(t), -std::cos(t));            // optical axis, looking down
  const Eigen::Vector3d x_axis(1.0, 0.0, 0.0);                             // image right
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);                     // image down
  const Eigen::Vector3d centre = -(pose.height_m / std::cos(t)) * z_axis;  // aims at the world origin
  Eigen::Matrix3d r;
  r.col(0) = x_axis;
  r.col(1) = y_axis;
  r.col(2) = z_axis;
  r = r * Eigen::AngleAxisd(pose.roll_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(pose.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = yaw * r;
  m.topRightCorner<3, 1>() = yaw * centre;
  return m;
}

Eigen::Matrix4d SceneCamera::camera_from_world() const {
  const Eigen::Matrix4d w = world_from_camera();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = w.topLeftCorner<3, 3>().transpose();
  m.topRightCorner<3, 1>() = -w.topLeftCorner<3, 3>().transpose() * w.topRightCorner<3, 1>();
  return m;
}

Eigen::Vector2d SceneCamera::project(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector3d SceneCamera::deproject(double u, double v, double z) const {
  return {(u - cx) * z / fx, (v - cy) * z / fy, z};
}

void validate_scene_camera(const SceneCamera& c) {
  if (c.width < 32 || c.width > kMaxCameraSide || c.height < 32 || c.height > kMaxCameraSide)
    throw Error("camera: image size " + std::to_string(c.width) + "x" + std::to_string(c.height) + " out of range");
  if (!(c.fx > 0) || !(c.fy > 0)) throw Error("camera: focal lengths must be positive");
  if (!(c.cx >= 0 && c.cx < c.width && c.cy >= 0 && c.cy < c.height))
    throw Error("camera: principal point outside the image");
  if (!(c.pose.height_m > 0.1 && c.pose.height_m < 5.0)) throw Error("camera: height must be in (0.1, 5) m");
  if (!(std::abs(c.pose.tilt_deg) < 60.0)) throw Error("camera: tilt must be within ±60°");
  if (!std::isfinite(c.pose.yaw_deg)) throw Error("camera: yaw must be finite");
  if (!(std::abs(c.pose.roll_deg) <= 45.0)) throw Error("camera: roll must be within ±45°");
}

nlohmann::json scene_camera_to_json(const SceneCamera& c) {
  nlohmann::json j;
  j["width"] = c.width;
  j["height"] = c.height;
  j["fx"] = c.fx;
  j["fy"] = c.fy;
  j["cx"] = c.cx;
  j["cy"] = c.cy;
  j["height_m"] = c.pose.height_m;
  j["tilt_deg"] = c.pose.tilt_deg;
  j["yaw_deg"] = c.pose.yaw_deg;
  j["roll_deg"] = c.pose.roll_deg;
  j["depth_kind"] = depth_kind_name(c.depth_kind);
  const Eigen::Matrix4d m = c.world_from_camera();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  j["world_from_camera"] = rows;
  j["conventions"] = {
      {"camera_frame", "x right, y down, z forward (OpenCV); pixel centres at integer coordinates"},
      {"world_frame", "table frame: origin on the table surface, z up"},
      {"depth", c.depth_kind == DepthKind::range
                    ? "float32 TIFF, Euclidean range from the camera centre in metres, 0 = missing"
                    : "float32 TIFF, camera z in metres, 0 = missing"},
  };
  return j;
}

SceneCamera scene_camera_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw Error("camera.json: not a JSON object");
  SceneCamera c;
  c.width = json::integer<int>(j, "width", "camera.json", 32, kMaxCameraSide);  // as validate_scene_camera
  c.height = json::integer<int>(j, "height", "camera.json", 32, kMaxCameraSide);
  c.fx = number(j, "fx");
  c.fy = number(j, "fy");
  c.cx = number(j, "cx");
  c.cy = number(j, "cy");
  c.pose.height_m = number(j, "height_m");
  c.pose.tilt_deg = number(j, "tilt_deg");
  c.pose.yaw_deg = number(j, "yaw_deg");
  c.pose.roll_deg = optional_number(j, "roll_deg", 0.0);
  c.depth_kind = depth_kind_from_json(j);
  validate_scene_camera(c);
  return c;
}

void write_scene_camera(const std::string& path, const SceneCamera& camera) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot open for writing");
  out << scene_camera_to_json(camera).dump(2) << "\n";
  if (!out) throw Error(path + ": write failed");
}

SceneCamera read_scene_camera(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open camera file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": invalid JSON (" + e.what() + ")");
  }
  try {
    return scene_camera_from_json(j);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace grconv::synth
