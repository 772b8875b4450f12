#include "model/tools/synth/scene_generator.hpp"

#include <cmath>
#include <numbers>

#include "model/base/error.hpp"
#include "model/tools/synth/scene_tracer.hpp"

namespace grconv::synth {
namespace {

constexpr double kPi = std::numbers::pi;

double floor_mod(double a, double b) { return a - b * std::floor(a / b); }

SceneAppearance random_appearance(SceneRandom& rng, const SceneSurroundings& around) {
  SceneAppearance a;
  if (rng.chance(0.7)) {  // white / light grey boards, as in the Cornell set-up
    const double v = rng.uniform(0.78, 0.95);
    a.table_albedo = {v * rng.uniform(0.97, 1.0), v * rng.uniform(0.97, 1.0), v * rng.uniform(0.95, 1.0)};
  } else {  // wood or grey tables
    const double v = rng.uniform(0.45, 0.8);
    a.table_albedo = rng.chance(0.5) ? Eigen::Vector3d(v, 0.78 * v, 0.55 * v) : Eigen::Vector3d(v, v, v);
  }
  const double f = rng.uniform(0.15, 0.35);
  a.floor_albedo = {f, 0.9 * f, 0.8 * f};
  a.table_x0 = -rng.uniform(around.half_width_min, around.half_width_max);
  a.table_x1 = rng.uniform(around.half_width_min, around.half_width_max);
  a.table_y0 = -rng.uniform(around.near_min, around.near_max);
  a.table_y1 = rng.uniform(around.far_min, around.far_max);
  a.floor_z = -rng.uniform(around.floor_drop_min, around.floor_drop_max);
  for (auto& g : a.texture) g = {rng.uniform(3.0, 60.0), rng.uniform(0.0, kPi), rng.uniform(0.0, 0.025)};
  const double azimuth = rng.uniform(0.0, 2 * kPi), elevation = rng.uniform(55.0, 85.0) * kPi / 180.0;
  a.light_dir = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
  a.ambient = rng.uniform(0.3, 0.5);
  a.specular = rng.uniform(0.0, 0.25);
  a.gain = rng.uniform(0.85, 1.1);
  a.white_balance = {rng.uniform(0.95, 1.05), 1.0, rng.uniform(0.95, 1.05)};
  if (around.backdrop) {  // drawn last, so scenes without one keep their numbers
    a.backdrop_y = a.table_y1 - rng.uniform(0.0, 0.06);
    a.backdrop_x0 = a.table_x0 + rng.uniform(-0.1, 0.2);
    a.backdrop_x1 = a.table_x1 - rng.uniform(-0.1, 0.2);
    a.backdrop_top = rng.uniform(0.35, 0.7);
    const double v = rng.uniform(0.8, 0.95);
    a.backdrop_albedo = {v, v, v * rng.uniform(0.95, 1.0)};
  }
  return a;
}

std::vector<SynthObject> random_layout(SceneRandom& rng, const SceneConfig& config) {
  const int count = rng.integer(config.min_objects, config.max_objects);
  const double cx = rng.uniform(-config.centre_jitter, config.centre_jitter);
  const double cy = config.centre_y + rng.uniform(-0.8 * config.centre_jitter, 0.8 * config.centre_jitter);
  std::vector<SynthObject> objects;
  for (int i = 0; i < count; ++i) {
    SynthObject object = make_object(ObjectKind(rng.integer(0, kObjectKinds - 1)), rng);
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double r = std::sqrt(rng.uniform()) * config.placement_radius * (objects.empty() ? 0.4 : 1.0);
      const double phi = rng.uniform(0.0, 2 * kPi), yaw = rng.uniform(0.0, 2 * kPi);
      const double x = cx + r * std::cos(phi), y = cy + r * std::sin(phi);
      bool free = true;
      for (const auto& other : objects)
        if (std::hypot(other.x - x, other.y - y) < other.radius + object.radius + 0.012) free = false;
      if (!free) continue;
      place_object(object, x, y, yaw);
      objects.push_back(std::move(object));
      break;
    }
  }
  return objects;
}

// Projects a 3-D candidate to the image; false when it is hidden or leaves the image.
bool project_grasp(const GraspCandidate& g, const SceneConfig& config, const SceneTracer& tracer, SceneGrasp& out) {
  const SceneCamera& cam = config.camera;
  const Eigen::Matrix4d c = cam.camera_from_world();
  auto to_camera = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return c.topLeftCorner<3, 3>() * p + c.topRightCorner<3, 1>();
  };
  const Eigen::Vector3d axis(std::cos(g.closing_yaw), std::sin(g.closing_yaw), 0.0);
  const double half = 0.5 * g.contact + config.gripper.margin;
  const Eigen::Vector3d pc = to_camera(g.centre);
  const Eigen::Vector2d centre = cam.project(pc);
  const Eigen::Vector2d a = cam.project(to_camera(g.centre - half * axis));
  const Eigen::Vector2d b = cam.project(to_camera(g.centre + half * axis));
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  out.u = centre.x();
  out.v = centre.y();
  out.angle = floor_mod(std::atan2(-dy, dx) + kPi / 2, kPi) - kPi / 2;
  out.length = std::hypot(dx, dy);
  out.width = out.length / 2;
  out.depth = pc.z();
  out.object = g.object;
  // Grasp.as_gr (docs/pipeline.md), written as (x = column, y = row).
  const double xo = std::cos(out.angle), yo = std::sin(out.angle), hl = out.length / 2, hw = out.width / 2;
  const double y1 = out.v + hl * yo, x1 = out.u - hl * xo, y2 = out.v - hl * yo, x2 = out.u + hl * xo;
  out.corners = {Eigen::Vector2d(x1 - hw * yo, y1 - hw * xo), Eigen::Vector2d(x2 - hw * yo, y2 - hw * xo),
                 Eigen::Vector2d(x2 + hw * yo, y2 + hw * xo), Eigen::Vector2d(x1 + hw * yo, y1 + hw * xo)};
  for (const auto& p : out.corners)
    if (p.x() < 0 || p.x() > cam.width - 1 || p.y() < 0 || p.y() > cam.height - 1) return false;
  const SurfaceHit hit = tracer.trace_pixel(out.u, out.v);
  return hit.object == g.object && std::abs(hit.t - pc.z()) < 0.006;
}

}  // namespace

void validate_scene_config(const SceneConfig& config) {
  validate_scene_camera(config.camera);
  if (config.min_objects < 1 || config.max_objects < config.min_objects || config.max_objects > 8)
    throw Error("synthetic scenes: object count range must satisfy 1 <= min <= max <= 8");
  if (!(config.placement_radius > 0 && config.placement_radius < 0.5))
    throw Error("synthetic scenes: placement radius must be in (0, 0.5) m");
  const auto& around = config.surroundings;
  if (!(around.floor_drop_min > 0 && around.floor_drop_max >= around.floor_drop_min && around.floor_drop_max < 3))
    throw Error("synthetic scenes: floor drop must satisfy 0 < min <= max < 3 m");
  if (!(around.half_width_min > 0.05 && around.half_width_max >= around.half_width_min && around.near_min > 0.05 &&
        around.near_max >= around.near_min && around.far_min > 0.05 && around.far_max >= around.far_min))
    throw Error("synthetic scenes: table extents must satisfy 0.05 m < min <= max");
  if (!(std::abs(config.centre_y) < 0.5))
    throw Error("synthetic scenes: scene centre must be within 0.5 m of the aim point");
  if (!(config.gripper.max_contact > 0.01) || !(config.gripper.spacing > 0.001) || config.gripper.angle_steps < 1)
    throw Error("synthetic scenes: invalid gripper model");
}

SceneConfig cornell_scene_config() {
  SceneConfig c;
  c.camera = cornell_scene_camera();
  c.surroundings.floor_drop_min = 0.01;
  c.surroundings.floor_drop_max = 0.06;
  c.surroundings.backdrop = true;
  // Cornell's board fills most of the frame and its backdrop stands at about row 125, ~0.55 m beyond the
  // aim point; the objects lie near row 290, ~0.12 m nearer than it.
  c.surroundings.half_width_min = 0.45;
  c.surroundings.half_width_max = 0.7;
  c.surroundings.near_min = 0.55;
  c.surroundings.near_max = 0.8;
  c.surroundings.far_min = 0.45;
  c.surroundings.far_max = 0.65;
  c.centre_y = -0.12;
  return c;
}

SceneGenerator::SceneGenerator(uint64_t seed, SceneConfig config) : seed_(seed), config_(std::move(config)) {
  validate_scene_config(config_);
}

SyntheticScene SceneGenerator::scene(int index) const {
  if (index < 0) throw Error("synthetic scenes: negative scene index " + std::to_string(index));
  SceneRandom rng(seed_, uint64_t(index));
  for (int attempt = 0; attempt < 64; ++attempt) {
    SyntheticScene s;
    s.index = index;
    s.appearance = random_appearance(rng, config_.surroundings);
    s.objects = random_layout(rng, config_);
    const SceneTracer tracer(s, config_.camera);
    for (const auto& candidate : plan_grasps(s.objects, config_.gripper)) {
      SceneGrasp g;
      if (project_grasp(candidate, config_, tracer, g)) s.grasps.push_back(g);
    }
    if (!s.grasps.empty()) return s;
  }
  throw Error("synthetic scenes: no graspable layout for scene " + std::to_string(index) +
              " (the camera does not see the table centre?)");
}

void SceneGenerator::render(int index, RgbdFrame& frame, std::vector<SceneGrasp>* grasps) const {
  const SyntheticScene s = scene(index);
  render(s, frame.rgb, frame.depth);
  if (grasps) *grasps = s.grasps;
}

GraspRectangle to_grasp_rectangle(const SceneGrasp& grasp) {
  GraspRectangle r;
  for (size_t i = 0; i < 4; ++i) r.points[i] = {grasp.corners[i].y(), grasp.corners[i].x()};
  return r;
}

}  // namespace grconv::synth
