#pragma once
// Antipodal top-down grasps from the objects' geometry: a parallel-jaw gripper closing across a
// part between two parallel faces (boxes), through the axis (cylinders), at several positions along
// the part; candidates whose fingers would land on any part (the same object's or another's) are
// dropped. Candidates are 3-D (world frame); the scene generator projects them to image rectangles.
#include <vector>

#include <Eigen/Core>

#include "model/tools/synth/objects.hpp"

namespace grconv::synth {

struct GripperModel {
  double max_contact = 0.08;        // widest part the jaws can close on (m)
  double margin = 0.01;             // opening beyond the contact on each side: rectangle length = contact + 2·margin
  double finger_gap = 0.004;        // clearance between a finger and the part before closing
  double finger_thickness = 0.012;  // finger size along the closing axis
  double finger_width = 0.02;       // finger size across the closing axis
  double spacing = 0.018;           // between grasp positions along a part
  int angle_steps = 12;             // grasp directions through a cylinder's axis (every 180°/12 = 15°)
  double min_height = 0.008;        // parts lower than this are not grasped
};

struct GraspCandidate {
  Eigen::Vector3d centre;  // on top of the part (world, metres)
  double closing_yaw = 0;  // direction of the closing axis on the table (radians)
  double contact = 0;      // width of the part between the jaws (m)
  int object = -1, part = -1;
};

// Every candidate for one part of an object (no collision checks yet).
std::vector<GraspCandidate> part_grasp_candidates(const Part& part, const GripperModel& gripper);

// True when either finger's footprint overlaps any part of any object.
bool fingers_collide(const GraspCandidate& grasp, const std::vector<SynthObject>& objects, const GripperModel& gripper);

// Candidates of all objects' parts that pass the finger check.
std::vector<GraspCandidate> plan_grasps(const std::vector<SynthObject>& objects, const GripperModel& gripper);

}  // namespace grconv::synth
