#pragma once
// Where the demo's table and camera are in Baxter's base frame. The synthetic scenes (model/tools/synth) live in
// a table frame: origin on the table surface under the camera's aim point, z up, the camera tilted towards
// +y. The demo puts that frame in front of the left arm, its +y pointing away from the robot (base +x), so
// the camera looks forward and down at the table; base_T_camera = base_T_table · table_T_camera.
#include <Eigen/Geometry>

#include "model/base/scene_camera.hpp"

namespace grconv::task {

// Table surface at base z = −0.20 m (Baxter's base sits at the torso, about 0.93 m above the floor on its
// pedestal; the reference's place position has the same height), aim point 0.65 m forward and 0.15 m
// to the left of the base origin.
Eigen::Isometry3d demo_base_T_table();

// The camera of a synthetic scene (camera.json) placed with `base_T_table`.
Eigen::Isometry3d base_T_camera_of(const synth::SceneCamera& camera, const Eigen::Isometry3d& base_T_table);

// The demo's default: the synthetic generator's default camera over the demo table.
Eigen::Isometry3d demo_base_T_camera();

}  // namespace grconv::task
