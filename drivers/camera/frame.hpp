#pragma once
// One camera frame as a source delivers it: the images, when they were captured, the camera's
// intrinsics and the window the network should see.
#include <cstdint>
#include <string>

#include "calib/camera.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "model/runtime/preprocess/rgbd_frame.hpp"

namespace grconv::camera {

struct Frame {
  RgbdFrame image;                     // rgb CV_8UC3 (R,G,B), depth CV_32FC1 metres (empty for RGB-only sources)
  calib::CameraIntrinsics intrinsics;  // of the colour image (depth is registered to it)
  CropWindow crop;                     // the square window fed to the network (resized to its input size)
  uint64_t sequence = 0;               // frame number from 0; frames skipped as corrupt leave gaps
  int64_t capture_wall_ns = 0;         // CLOCK_REALTIME at capture (the GraspArray header stamp)
  int64_t capture_mono_ns = 0;         // CLOCK_MONOTONIC at capture (latencies)
  std::string name;                    // replay: the file stem ("pcd0190"); live: ""
  std::string frame_id;                // the camera's TF frame when the source names it (ROS image topics)
};

}  // namespace grconv::camera
