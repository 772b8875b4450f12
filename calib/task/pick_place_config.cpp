#include "calib/task/pick_place_config.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "calib/calib_file.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/task/demo_scene.hpp"
#include "model/base/json_checked.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::task {
namespace {

using nlohmann::json;

struct Reader {
  const json& j;
  const std::string& path;

  bool has(const char* key) const { return j.contains(key); }
  double number(const char* key) const {
    if (!j[key].is_number()) throw Error(path + ": '" + key + "' must be a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) throw Error(path + ": '" + key + "' is not finite");
    return v;
  }
  void get(const char* key, double& out) const {
    if (has(key)) out = number(key);
  }
  void get(const char* key, int& out) const {
    if (has(key)) out = grconv::json::integer<int>(j, key, path);  // the ranges are checked by validate()
  }
  template <int N>
  void get(const char* key, Eigen::Matrix<double, N, 1>& out) const {
    if (!has(key)) return;
    if (!j[key].is_array() || j[key].size() != size_t{N})
      throw Error(path + ": '" + key + "' must be an array of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) {
      const json& v = j[key][static_cast<size_t>(i)];
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw Error(path + ": '" + key + "' has a non-finite or non-number entry");
      out[i] = v.get<double>();
    }
  }
  std::string string(const char* key) const {
    if (!j[key].is_string()) throw Error(path + ": '" + key + "' must be a string");
    return j[key].get<std::string>();
  }
};

const char* const kKeys[] = {"limb",
                             "hand_to_tip_m",
                             "hand_eye_file",
                             "scene_camera_file",
                             "place_position_m",
                             "hover_m",
                             "grasp_depth_m",
                             "table_z_m",
                             "table_clearance_m",
                             "workspace_min_m",
                             "workspace_max_m",
                             "min_quality",
                             "max_candidates",
                             "straightness_m",
                             "rate_hz",
                             "speed_scale",
                             "max_accel_rad_s2",
                             "settle_rad",
                             "settle_timeout_s",
                             "home_rad",
                             "gripper_open",
                             "gripper_closed",
                             "gripper_force",
                             "gripper_tolerance",
                             "gripper_timeout_s",
                             "grasp_timeout_s",
                             "joint_state_timeout_s",
                             "resume_after_s",
                             "cycles",
                             "ik_position_tolerance_m",
                             "ik_orientation_tolerance_rad",
                             "ik_random_seeds",
                             "comment"};

}  // namespace

bool Workspace::contains(const Eigen::Vector3d& p) const {
  return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
}

PickPlaceConfig::PickPlaceConfig()
    : hand_to_tip_m(kin::kElectricGripperTip), base_T_camera(demo_base_T_camera()), home_rad(kin::baxter_neutral()) {}

void PickPlaceConfig::validate() const {
  auto positive = [](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(std::string("config: '") + key + "' must be positive");
  };
  positive(hover_m, "hover_m");
  positive(rate_hz, "rate_hz");
  positive(max_accel_rad_s2, "max_accel_rad_s2");
  positive(settle_rad, "settle_rad");
  positive(settle_timeout_s, "settle_timeout_s");
  positive(gripper_tolerance, "gripper_tolerance");
  positive(gripper_timeout_s, "gripper_timeout_s");
  positive(grasp_timeout_s, "grasp_timeout_s");
  positive(joint_state_timeout_s, "joint_state_timeout_s");
  positive(straightness_m, "straightness_m");
  positive(ik.position_tolerance, "ik_position_tolerance_m");
  positive(ik.orientation_tolerance, "ik_orientation_tolerance_rad");
  if (!(hand_to_tip_m >= 0.0 && hand_to_tip_m < 0.5)) throw Error("config: 'hand_to_tip_m' must be in [0, 0.5)");
  if (!(speed_scale > 0.0 && speed_scale <= 1.0)) throw Error("config: 'speed_scale' must be in (0, 1]");
  if (!(resume_after_s >= 0.0)) throw Error("config: 'resume_after_s' must be >= 0");
  if (!(grasp_depth_m >= 0.0 && grasp_depth_m < 0.1)) throw Error("config: 'grasp_depth_m' must be in [0, 0.1)");
  if (!(table_clearance_m >= 0.0)) throw Error("config: 'table_clearance_m' must be >= 0");
  if (!(min_quality >= 0.0 && min_quality <= 1.0)) throw Error("config: 'min_quality' must be in [0, 1]");
  if (max_candidates < 1) throw Error("config: 'max_candidates' must be >= 1");
  if (cycles < 0) throw Error("config: 'cycles' must be >= 0");
  if (ik.random_seeds < 0) throw Error("config: 'ik_random_seeds' must be >= 0");
  for (double g : {gripper_open, gripper_closed, gripper_force})
    if (!(g >= 0.0 && g <= 100.0)) throw Error("config: gripper positions and force must be in [0, 100]");
  if (!(workspace.min.array() < workspace.max.array()).all())
    throw Error("config: 'workspace_min_m' must be below 'workspace_max_m' on every axis");
  if (!base_T_camera.matrix().allFinite()) throw Error("config: camera pose is not finite");
  if (!place_position_m.allFinite() || !home_rad.allFinite()) throw Error("config: non-finite place or home");
  if (place_position_m.z() < table_z_m + table_clearance_m)
    throw Error("config: 'place_position_m' is below the table");
}

PickPlaceConfig read_pick_place_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open controller config");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(path + ": controller config must be a JSON object");
  for (const auto& item : j.items()) {
    bool known = false;
    for (const char* k : kKeys) known = known || item.key() == k;
    if (!known) throw Error(path + ": unknown key '" + item.key() + "'");
  }
  const Reader r{j, path};
  PickPlaceConfig c;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto relative = [&](const std::string& p) {
    const std::filesystem::path fp(p);
    return (fp.is_absolute() ? fp : dir / fp).string();
  };
  if (r.has("limb")) c.limb = kin::parse_limb(r.string("limb"));
  r.get("hand_to_tip_m", c.hand_to_tip_m);
  if (r.has("hand_eye_file") && r.has("scene_camera_file"))
    throw Error(path + ": give 'hand_eye_file' or 'scene_camera_file', not both");
  if (r.has("hand_eye_file")) {
    c.base_T_camera = calib::read_hand_eye(relative(r.string("hand_eye_file")));
    c.camera_id = calib::read_hand_eye_camera_id(relative(r.string("hand_eye_file")));
  }
  if (r.has("scene_camera_file"))
    c.base_T_camera = base_T_camera_of(synth::read_scene_camera(relative(r.string("scene_camera_file"))),
                                       demo_base_T_table());
  r.get("place_position_m", c.place_position_m);
  r.get("hover_m", c.hover_m);
  r.get("grasp_depth_m", c.grasp_depth_m);
  r.get("table_z_m", c.table_z_m);
  r.get("table_clearance_m", c.table_clearance_m);
  r.get("workspace_min_m", c.workspace.min);
  r.get("workspace_max_m", c.workspace.max);
  r.get("min_quality", c.min_quality);
  r.get("max_candidates", c.max_candidates);
  r.get("straightness_m", c.straightness_m);
  r.get("rate_hz", c.rate_hz);
  r.get("speed_scale", c.speed_scale);
  r.get("max_accel_rad_s2", c.max_accel_rad_s2);
  r.get("settle_rad", c.settle_rad);
  r.get("settle_timeout_s", c.settle_timeout_s);
  r.get("home_rad", c.home_rad);
  r.get("gripper_open", c.gripper_open);
  r.get("gripper_closed", c.gripper_closed);
  r.get("gripper_force", c.gripper_force);
  r.get("gripper_tolerance", c.gripper_tolerance);
  r.get("gripper_timeout_s", c.gripper_timeout_s);
  r.get("grasp_timeout_s", c.grasp_timeout_s);
  r.get("joint_state_timeout_s", c.joint_state_timeout_s);
  r.get("resume_after_s", c.resume_after_s);
  r.get("cycles", c.cycles);
  r.get("ik_position_tolerance_m", c.ik.position_tolerance);
  r.get("ik_orientation_tolerance_rad", c.ik.orientation_tolerance);
  r.get("ik_random_seeds", c.ik.random_seeds);
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return c;
}

std::string describe(const PickPlaceConfig& c) {
  std::ostringstream s;
  const Eigen::Vector3d t = c.base_T_camera.translation();
  const Eigen::Quaterniond q(c.base_T_camera.linear());
  s << "limb " << kin::limb_name(c.limb) << ", hand→tip " << c.hand_to_tip_m << " m\n"
    << "camera in base: t [" << t.transpose() << "] m, q xyzw [" << q.coeffs().transpose() << "]\n"
    << "place [" << c.place_position_m.transpose() << "] m, hover " << c.hover_m << " m, grasp depth "
    << c.grasp_depth_m << " m, table z " << c.table_z_m << " m\n"
    << "rate " << c.rate_hz << " Hz, speed scale " << c.speed_scale << ", accel " << c.max_accel_rad_s2
    << " rad/s², watchdog grasps " << c.grasp_timeout_s << " s / joints " << c.joint_state_timeout_s << " s";
  return s.str();
}

}  // namespace grconv::task
