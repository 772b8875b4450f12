#pragma once
// The catalogue of synthetic objects: boxes, upright and lying cylinders, L- and T-shapes, mugs with a
// handle and tools (a handle with a head), with sizes drawn from ranges typical of the Cornell objects.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/tools/synth/primitives.hpp"
#include "model/tools/synth/scene_random.hpp"

namespace grconv::synth {

enum class ObjectKind { box, cylinder, lying_cylinder, l_shape, t_shape, mug, tool };
inline constexpr int kObjectKinds = 7;
const char* object_kind_name(ObjectKind kind);

struct SynthObject {
  ObjectKind kind = ObjectKind::box;
  std::vector<Part> parts;                // world placement once placed (local, centred at the origin, before)
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};  // linear RGB in [0, 1]
  bool dark_to_ir = false;                // absorbs the depth sensor's light: extra missing pixels
  double radius = 0;                      // of its footprint around its centre (placement spacing)
  double x = 0, y = 0, yaw = 0;           // placement
};

// A random object of the given kind in its local frame (centred at the origin, yaw 0).
SynthObject make_object(ObjectKind kind, SceneRandom& rng);

// Moves an object's parts to (x, y) with yaw on the table.
void place_object(SynthObject& object, double x, double y, double yaw);

}  // namespace grconv::synth
