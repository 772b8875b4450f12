#pragma once
// Calibration results on disk: JSON with the units in the key names, a type tag and a version.
//   intrinsics: {"type": "grconv.camera_intrinsics", "version": 1, "width_px", "height_px", "fx_px", "fy_px",
//                "cx_px", "cy_px", "distortion": {"model": "opencv_k1k2p1p2k3", "coefficients": [5]},
//                "rms_reprojection_px", "views"}
//   hand-eye:   {"type": "grconv.hand_eye", "version": 1, "setup": "eye_to_hand", "parent_frame": "base",
//                "child_frame": "camera", "translation_m": [3], "rotation_xyzw": [4], "matrix": [[4]×4],
//                "residual": {"rms_mm", "max_mm", "rms_deg", "max_deg"}, "method", "refined",
//                "reprojection_rms_px", "stations", optional "camera_id" (the edge node's --camera-id the
//                calibration is for; files without it are read as before)}
//   RGB-D:      {"type": "grconv.rgbd_calibration", "version": 1, "colour": {intrinsics members},
//                "depth": {intrinsics members}, "depth_to_colour": {"rotation": [9] (row-major),
//                "translation_m": [3]}}
// Readers check every field and throw grconv::Error naming the file and the problem.
#include <string>

#include "calib/hand_eye.hpp"
#include "calib/intrinsics.hpp"

namespace grconv::calib {

void write_intrinsics(const std::string& path, const IntrinsicsResult& result);
CameraIntrinsics read_intrinsics(const std::string& path);

// A camera with separate colour and depth sensors: both intrinsics and the depth → colour extrinsics.
struct RgbdCalibration {
  CameraIntrinsics colour, depth;
  Eigen::Isometry3d colour_T_depth = Eigen::Isometry3d::Identity();  // a point in depth's frame → colour's
};
RgbdCalibration read_rgbd_calibration(const std::string& path);

void write_hand_eye(const std::string& path, const HandEyeResult& result);
// The same with more top-level members: `extra_members` is a JSON object (a cell calibration's "calibration"
// record of how the result was validated). Throws grconv::Error when it is not an object or repeats a key.
void write_hand_eye(const std::string& path, const HandEyeResult& result, const std::string& extra_members);
// base_T_camera from a hand-eye file (the "translation_m" and "rotation_xyzw" fields).
Eigen::Isometry3d read_hand_eye(const std::string& path);
// The file's "camera_id": "" when it has none; a non-string, empty or over 64-byte (the IDL's bound) one is an error.
std::string read_hand_eye_camera_id(const std::string& path);

}  // namespace grconv::calib
