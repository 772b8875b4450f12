// SceneGenerator::render: ray-cast colour and depth images of a synthetic scene, with a depth sensor's
// noise and missing pixels; depth as camera z or as range (the camera's depth_kind) (see scene_generator.hpp for the
// model).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "model/tools/synth/scene_generator.hpp"
#include "model/tools/synth/scene_tracer.hpp"

namespace grconv::synth {
namespace {

constexpr double kPi = std::numbers::pi;

// Fine grain of the table surface: a hash of the 2 mm cell, in [−1, 1] (no random state, so it is the same
// in every frame of the scene wherever the camera looks).
double grain(double x, double y, uint64_t salt) {
  const int64_t ix = int64_t(std::floor(x * 500.0)), iy = int64_t(std::floor(y * 500.0));
  const uint64_t h = mix_seed(uint64_t(ix) * 0x9E3779B97F4A7C15ull ^ uint64_t(iy) * 0xC2B2AE3D27D4EB4Full ^ salt);
  return double(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

Eigen::Vector3d surface_albedo(const SyntheticScene& s, const SurfaceHit& hit, uint64_t salt) {
  const auto& a = s.appearance;
  if (hit.object >= 0) return s.objects[size_t(hit.object)].albedo;
  const double x = hit.point.x(), y = hit.point.y();
  if (hit.object == kSurfaceBackdrop) return a.backdrop_albedo * (1.0 + 0.01 * grain(x, hit.point.z(), salt ^ 0xB7));
  if (hit.object == kSurfaceFloor) return a.floor_albedo * (1.0 + 0.15 * grain(x, y, salt ^ 0xF1));
  double k = 1.0 + 0.02 * grain(x, y, salt);
  for (const auto& g : a.texture) k += g.z() * std::sin(2 * kPi * g.x() * (x * std::cos(g.y()) + y * std::sin(g.y())));
  return a.table_albedo * k;
}

// Axial noise of a structured-light sensor (Nguyen et al. 2012, Kinect): σ grows with z² and near grazing angles.
double axial_sigma(double z, double theta) {
  const double grazing = theta * theta / std::max(1e-3, (kPi / 2 - theta) * (kPi / 2 - theta));
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4) + 0.0001 / std::sqrt(z) * grazing;
}

}  // namespace

void SceneGenerator::render(const SyntheticScene& s, cv::Mat& rgb, cv::Mat& depth) const {
  const SceneCamera& cam = config_.camera;
  const int h = cam.height, w = cam.width;
  rgb.create(h, w, CV_8UC3);
  depth.create(h, w, CV_32FC1);
  const SceneTracer tracer(s, cam);
  SceneRandom noise(seed_ ^ 0xD1B54A32D192ED03ull, uint64_t(s.index));
  const uint64_t salt = mix_seed(seed_ * 31 + uint64_t(s.index));
  const auto& a = s.appearance;
  const Eigen::Vector3d projector = tracer.camera_centre() +
                                    config_.projector_baseline * tracer.camera_rotation().col(0);
  const Eigen::Vector3d light = a.light_dir.normalized();
  const bool range_depth = cam.depth_kind == DepthKind::range;

  cv::Mat colour(h, w, CV_32FC3);
  for (int v = 0; v < h; ++v) {
    auto* crow = colour.ptr<cv::Vec3f>(v);
    float* drow = depth.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      // Colour: Lambert + Blinn-Phong, with cast shadows from a directional light.
      const SurfaceHit hit = tracer.trace_pixel(u, v);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      if (hit.object != kSurfaceNone) {
        const Eigen::Vector3d albedo = surface_albedo(s, hit, salt);
        const double lit = tracer.occluded(hit.point + 1e-5 * hit.normal, light, 1e3) ? 0.0 : 1.0;
        const double diffuse = std::max(0.0, hit.normal.dot(light)) * lit;
        c = albedo * (a.ambient + (1 - a.ambient) * diffuse);
        if (hit.object >= 0) {
          const Eigen::Vector3d view = (tracer.camera_centre() - hit.point).normalized();
          const double spec = std::max(0.0, hit.normal.dot((light + view).normalized()));
          c += Eigen::Vector3d::Constant(a.specular * std::pow(spec, 24.0) * lit);
        }
      }
      c = c.cwiseProduct(a.white_balance) * a.gain;
      for (int k = 0; k < 3; ++k) crow[u][k] = float(c[k] + (config_.depth_noise ? noise.normal(0.0, 0.01) : 0.0));

      // Depth: a ray through a laterally jittered position, axial noise, shadows of the projector.
      const double ju = config_.depth_noise ? noise.normal(0.0, 0.3) : 0.0;
      const double jv = config_.depth_noise ? noise.normal(0.0, 0.3) : 0.0;
      const SurfaceHit d = tracer.trace_pixel(u + ju, v + jv);
      double z = d.t;
      if (d.object != kSurfaceNone && config_.missing_depth) {
        const Eigen::Vector3d ray = (d.point - tracer.camera_centre()).normalized();
        const double theta = std::acos(std::clamp(-ray.dot(d.normal), 0.0, 1.0));
        const bool dark = d.object >= 0 && s.objects[size_t(d.object)].dark_to_ir && noise.chance(0.2);
        if (theta > 80.0 * kPi / 180.0 || dark || tracer.occluded(d.point + 1e-5 * d.normal, projector - d.point, 1.0))
          z = 0;
        else if (config_.depth_noise) z += noise.normal(0.0, axial_sigma(z, theta));
      } else if (d.object != kSurfaceNone && config_.depth_noise) {
        z += noise.normal(0.0, axial_sigma(z, 0.0));
      }
      if (range_depth)  // the length of the ray to the hit: Cornell's tiffs hold |p| of each cloud point
        z *= std::hypot((u + ju - cam.cx) / cam.fx, (v + jv - cam.cy) / cam.fy, 1.0);
      if (config_.depth_noise && z > 0) z = std::round(z * 1000.0) / 1000.0;  // 1 mm steps
      drow[u] = float(std::max(0.0, z));
    }
  }

  if (config_.missing_depth) {
    // Dropouts at depth edges (mixed pixels are rejected by real sensors), small holes and speckle.
    const cv::Mat before = depth.clone();
    for (int v = 1; v + 1 < h; ++v)
      for (int u = 1; u + 1 < w; ++u) {
        const float z = before.at<float>(v, u);
        if (z <= 0) continue;
        const float n[4] = {before.at<float>(v - 1, u), before.at<float>(v + 1, u), before.at<float>(v, u - 1),
                            before.at<float>(v, u + 1)};
        bool edge = false;
        for (float zn : n) edge = edge || (zn > 0 && std::abs(zn - z) > 0.012f);
        if (edge && noise.chance(0.4)) depth.at<float>(v, u) = 0;
      }
    const int holes = noise.integer(0, 6);
    for (int i = 0; i < holes; ++i) {
      const double hu = noise.uniform(0, w), hv = noise.uniform(0, h);
      const double ru = noise.uniform(1.0, 4.0), rv = noise.uniform(1.0, 4.0);
      for (int v = std::max(0, int(hv - rv)); v <= std::min(h - 1, int(hv + rv)); ++v)
        for (int u = std::max(0, int(hu - ru)); u <= std::min(w - 1, int(hu + ru)); ++u)
          if ((u - hu) * (u - hu) / (ru * ru) + (v - hv) * (v - hv) / (rv * rv) <= 1.0) depth.at<float>(v, u) = 0;
    }
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        if (noise.chance(0.002)) depth.at<float>(v, u) = 0;
  }

  // Optics: a slight blur, then 8-bit quantisation.
  cv::GaussianBlur(colour, colour, cv::Size(3, 3), 0.6, 0.6, cv::BORDER_REPLICATE);
  colour.convertTo(rgb, CV_8UC3, 255.0);
}

}  // namespace grconv::synth
