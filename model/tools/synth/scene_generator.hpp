#pragma once
// Synthetic RGB-D tabletop scenes with ground-truth grasp rectangles: 1–3 objects from the
// catalogue (objects.hpp) on a table plane, seen by a pinhole camera ~0.7 m above it (scene_camera.hpp; or
// Cornell's oblique Kinect and board set-up, cornell_scene_config),
// ray-cast to depth (camera z or Euclidean range in metres, with axial and lateral noise, 1 mm quantisation, projector
// shadows, edge and random dropouts as 0 = missing) and shaded to RGB (Lambert + specular, cast shadows, table texture,
// sensor noise and blur). Grasps are the antipodal top-down candidates of grasp_planner.hpp that are
// visible and lie inside the image, projected to rectangles in the reference convention (docs/pipeline.md).
// Everything is a pure function of (seed, index): any frame can be regenerated alone, in any order.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/runtime/decode/grasp_rectangle.hpp"
#include "model/runtime/preprocess/rgbd_frame.hpp"
#include "model/tools/synth/grasp_planner.hpp"
#include "model/tools/synth/objects.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::synth {

// What lies around the table top. Default: a table 0.6–0.8 m above the floor. Cornell's set-up: a white
// board a few centimetres above a carpet floor, and a white board standing up behind the objects.
struct SceneSurroundings {
  double floor_drop_min = 0.6, floor_drop_max = 0.8;  // table top above the floor (m)
  // Table top extent from the aim point (m): half-width along x, near (−y) and far (+y) edges.
  double half_width_min = 0.25, half_width_max = 0.5;
  double near_min = 0.22, near_max = 0.4, far_min = 0.22, far_max = 0.4;
  bool backdrop = false;  // a vertical board near the table's far edge
};

struct SceneConfig {
  SceneCamera camera;
  SceneSurroundings surroundings;
  GripperModel gripper;
  int min_objects = 1, max_objects = 3;
  double placement_radius = 0.11;    // object centres within this distance (m) of the scene centre
  double centre_jitter = 0.05;       // scene centre drawn within ±this (m) of (0, centre_y)
  double centre_y = 0.0;             // m along world y from the camera's aim point (+y: away from the camera)
  bool depth_noise = true;           // axial + lateral noise and 1 mm quantisation
  bool missing_depth = true;         // projector shadows, edge / random / dark-surface dropouts
  double projector_baseline = 0.05;  // m along the camera x axis (structured-light / stereo emitter)
};

void validate_scene_config(const SceneConfig& config);  // throws grconv::Error

// Cornell's camera (cornell_scene_camera) over a board on the floor with a backdrop behind it.
SceneConfig cornell_scene_config();

// One ground-truth grasp in image pixels. Corners follow the reference Grasp.as_gr order: p0→p1 along the
// closing axis, p1→p2 along the jaws; stored as (x = column, y = row) like the Cornell cpos lines.
struct SceneGrasp {
  double u = 0, v = 0;  // centre (column, row)
  double angle = 0;     // rad, anticlockwise on screen, in [−π/2, π/2)
  double length = 0;    // px: gripper opening (contact + 2 margins)
  double width = 0;     // px: jaw size = length / 2
  std::array<Eigen::Vector2d, 4> corners;
  double depth = 0;  // camera z of the grasp centre (m)
  int object = -1;
};

struct SceneAppearance {
  Eigen::Vector3d table_albedo, floor_albedo;
  double table_x0 = -0.4, table_x1 = 0.4, table_y0 = -0.3, table_y1 = 0.3;  // table top extent (world m)
  double floor_z = -0.75;
  // Vertical backdrop board in the plane y = backdrop_y, facing −y; none when backdrop_y is +inf.
  double backdrop_y = std::numeric_limits<double>::infinity(), backdrop_x0 = 0, backdrop_x1 = 0, backdrop_top = 0;
  Eigen::Vector3d backdrop_albedo{0.9, 0.9, 0.9};
  std::array<Eigen::Vector3d, 3> texture;  // table gratings: (frequency 1/m, direction rad, amplitude)
  Eigen::Vector3d light_dir;               // towards the light (unit)
  double ambient = 0.4, specular = 0.1, gain = 1.0;
  Eigen::Vector3d white_balance{1, 1, 1};
};

struct SyntheticScene {
  int index = 0;
  std::vector<SynthObject> objects;
  std::vector<SceneGrasp> grasps;
  SceneAppearance appearance;
};

class SceneGenerator {
 public:
  explicit SceneGenerator(uint64_t seed, SceneConfig config = {});

  uint64_t seed() const { return seed_; }
  const SceneConfig& config() const { return config_; }

  // The layout, appearance and ground truth of scene `index` (no pixels). index >= 0.
  SyntheticScene scene(int index) const;

  // Renders a scene: rgb CV_8UC3 in R,G,B order, depth CV_32FC1 (metres, camera z or range as the camera's
  // depth_kind says, 0 = missing). The Mats
  // are reused when they already have the camera's size and type.
  void render(const SyntheticScene& scene, cv::Mat& rgb, cv::Mat& depth) const;

  // scene(index) + render into a pipeline frame (the live synthetic camera source); grasps optional.
  void render(int index, RgbdFrame& frame, std::vector<SceneGrasp>* grasps = nullptr) const;

 private:
  uint64_t seed_;
  SceneConfig config_;
};

// The Cornell pcdNNNNcpos.txt text of a scene's grasps: 4 lines "x y" per rectangle (2 decimals).
std::string cornell_grasp_text(const std::vector<SceneGrasp>& grasps);

// A scene grasp as the metric's rectangle ([row, col] corners, unrounded).
GraspRectangle to_grasp_rectangle(const SceneGrasp& grasp);

// Writes pcdNNNNr.png, pcdNNNNd.tiff (float32) and pcdNNNNcpos.txt into `dir` (NNNN = index, 4+ digits).
void write_cornell_scene(const std::string& dir, int index, const cv::Mat& rgb, const cv::Mat& depth,
                         const std::vector<SceneGrasp>& grasps);

}  // namespace grconv::synth
