#include "drivers/camera/intrinsics_lookup.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "calib/calib_file.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::camera {
namespace fs = std::filesystem;

calib::CameraIntrinsics scene_camera_intrinsics(const synth::SceneCamera& c) {
  calib::CameraIntrinsics k;
  k.width = c.width;
  k.height = c.height;
  k.fx = c.fx;
  k.fy = c.fy;
  k.cx = c.cx;
  k.cy = c.cy;
  return k;
}

IntrinsicsChoice find_intrinsics(const std::string& explicit_path, const std::string& folder, NominalCamera nominal) {
  IntrinsicsChoice choice;
  choice.nominal = nominal;
  std::error_code ec;
  if (!explicit_path.empty()) {
    if (!fs::exists(explicit_path, ec)) throw Error("intrinsics file " + explicit_path + ": not found");
    choice.known = calib::read_intrinsics(explicit_path);
    choice.origin = explicit_path;
    return choice;
  }
  if (!folder.empty()) {
    const fs::path calib_file = fs::path(folder) / "intrinsics.json";
    const fs::path synth_file = fs::path(folder) / "camera.json";
    if (fs::exists(calib_file, ec)) {
      choice.known = calib::read_intrinsics(calib_file.string());
      choice.origin = calib_file.string();
      return choice;
    }
    if (fs::exists(synth_file, ec)) {
      choice.known = scene_camera_intrinsics(synth::read_scene_camera(synth_file.string()));
      choice.origin = synth_file.string();
      return choice;
    }
  }
  switch (nominal) {
    case NominalCamera::kinect: choice.origin = "nominal Kinect v1 intrinsics (fx = fy = 525 px at 640x480)"; break;
    case NominalCamera::jacquard:
      choice.origin = "nominal Jacquard intrinsics (60 degree horizontal field of view)";
      break;
    case NominalCamera::generic: choice.origin = "nominal intrinsics (fx = fy = 525 px scaled to 640 px width)"; break;
  }
  return choice;
}

calib::CameraIntrinsics nominal_intrinsics(NominalCamera camera, int width, int height) {
  calib::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  double f = 525.0 * width / 640.0;
  if (camera == NominalCamera::jacquard) f = 0.5 * width / std::tan(std::numbers::pi / 6);
  k.fx = k.fy = f;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

}  // namespace grconv::camera
