#pragma once
// Which intrinsics a source's frames carry: an explicit calibration file, else one stored beside the
// frames (intrinsics.json from `grconv calibrate`, camera.json from `grconv synth`), else nominal values
// for the dataset's camera (the datasets publish no calibration), which the source says it is using.
#include <optional>
#include <string>

#include "calib/camera.hpp"

namespace grconv::synth {
struct SceneCamera;
}

namespace grconv::camera {

enum class NominalCamera {
  kinect,    // Cornell (Kinect v1 colour camera): the usual ROS/openni defaults fx = fy = 525 px at 640×480
  jacquard,  // Jacquard renders: 60° horizontal field of view
  generic,   // anything else: Kinect-like, scaled to the image width
};

struct IntrinsicsChoice {
  std::optional<calib::CameraIntrinsics> known;  // from a file (its size is the frames' expected size)
  NominalCamera nominal = NominalCamera::generic;
  std::string origin;  // the file, or "nominal <camera>" (logged once)
};

// explicit_path beats the folder's files; throws grconv::Error when a file exists but is malformed.
IntrinsicsChoice find_intrinsics(const std::string& explicit_path, const std::string& folder, NominalCamera nominal);

// Nominal intrinsics for a frame of this size (principal point at the centre, no distortion).
calib::CameraIntrinsics nominal_intrinsics(NominalCamera camera, int width, int height);

// The intrinsics of a synthetic scene's camera (model/base/scene_camera.hpp: `grconv synth`'s camera.json, the
// synthetic source's frames): its size and pinhole, no distortion.
calib::CameraIntrinsics scene_camera_intrinsics(const synth::SceneCamera& camera);

}  // namespace grconv::camera
