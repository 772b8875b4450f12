#pragma once
// The synthetic scenes' camera: pinhole intrinsics (no distortion) and its pose above the table.
// World frame = table frame: origin on the table surface below the camera's aim point, z up.
// Camera frame: x right, y down (image rows), z forward (OpenCV convention). Depth images hold camera z in
// metres (what an RGB-D camera reports) unless depth_kind says range: the Euclidean distance that Cornell's
// depth tiffs hold (they are made from point clouds).
// Written to <scene dir>/camera.json by `grconv synth` for the edge node and the controller.
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace grconv::synth {

struct CameraPose {
  double height_m = 0.70;  // camera centre above the table surface
  double tilt_deg = 12.0;  // optical axis away from vertical, leaning towards the image top (+y world)
  double yaw_deg = 0.0;    // rotation of the whole rig about the table normal
  double roll_deg = 0.0;   // about the optical axis; > 0 turns the camera's x axis towards its y axis
};

enum class DepthKind { camera_z, range };
const char* depth_kind_name(DepthKind kind);  // "camera_z" or "range"

struct SceneCamera {
  int width = 640, height = 480;
  double fx = 600.0, fy = 600.0, cx = 319.5, cy = 239.5;  // pixel centres at integer coordinates
  CameraPose pose;
  DepthKind depth_kind = DepthKind::camera_z;  // what the depth images hold

  // 4×4 rigid transforms (metres): p_world = world_from_camera * p_camera.
  Eigen::Matrix4d world_from_camera() const;
  Eigen::Matrix4d camera_from_world() const;

  // Projects a camera-frame point (z > 0) to pixel coordinates (u = column, v = row).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  // Pixel + camera z → camera-frame point.
  Eigen::Vector3d deproject(double u, double v, double z) const;
};

// Cornell's Kinect as measured from its depth tiffs: a plane fit of the board in pcd0150-0199 (every frame
// the same) puts the camera 0.663 m above it, 55.4° from vertical, rolled -6.8°, at f = 575 px; range depth.
SceneCamera cornell_scene_camera();

void validate_scene_camera(const SceneCamera& camera);  // throws grconv::Error naming the bad field

nlohmann::json scene_camera_to_json(const SceneCamera& camera);
SceneCamera scene_camera_from_json(const nlohmann::json& j);  // throws grconv::Error on missing/bad fields

void write_scene_camera(const std::string& path, const SceneCamera& camera);
SceneCamera read_scene_camera(const std::string& path);

}  // namespace grconv::synth
