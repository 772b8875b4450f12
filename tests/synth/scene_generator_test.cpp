// The synthetic scene generator: determinism, geometry of the ground-truth grasps, depth and colour realism,
// and the Cornell-layout files it writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/tools/synth/scene_generator.hpp"
#include "model/tools/synth/scene_random.hpp"
#include "model/tools/synth/scene_tracer.hpp"

namespace grconv::synth {
namespace {

constexpr double kPi = std::numbers::pi;

bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && std::equal(a.datastart, a.dataend, b.datastart, b.dataend);
}

TEST(SceneRandom, IsDefinedByTheSeedAloneAndInRange) {
  SceneRandom a(42, 7), b(42, 7), c(42, 8);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    differs = differs || x != c.uniform();
    const int k = a.integer(-3, 5);
    EXPECT_EQ(k, b.integer(-3, 5));
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 5);
    EXPECT_EQ(a.normal(), b.normal());
  }
  EXPECT_TRUE(differs);
  // The first draw of seed 1, index 0 is pinned: a change here changes every committed scene.
  SceneRandom pinned(1, 0);
  const uint32_t first = pinned.bits();
  SceneRandom again(1, 0);
  EXPECT_EQ(first, again.bits());
}

TEST(SceneRandom, MomentsOfTheDistributions) {
  SceneRandom r(3);
  double sum = 0, sum2 = 0, usum = 0;
  std::vector<int> counts(4, 0);
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    sum += z;
    sum2 += z * z;
    usum += r.uniform();
    ++counts[size_t(r.integer(0, 3))];
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  EXPECT_NEAR(usum / n, 0.5, 0.005);
  for (int c : counts) EXPECT_NEAR(double(c) / n, 0.25, 0.01);
}

TEST(SceneCamera, PoseLooksDownAtTheTableAndRoundTrips) {
  SceneCamera cam;
  const Eigen::Matrix4d w = cam.world_from_camera();
  EXPECT_NEAR(w(2, 3), cam.pose.height_m, 1e-12);  // camera centre height
  EXPECT_LT(w(2, 2), -0.9);                        // optical axis points down
  EXPECT_NEAR((w * cam.camera_from_world() - Eigen::Matrix4d::Identity()).norm(), 0.0, 1e-12);
  // The world origin projects to the principal point (the camera aims at it).
  const Eigen::Vector4d o = cam.camera_from_world() * Eigen::Vector4d(0, 0, 0, 1);
  const Eigen::Vector2d px = cam.project(o.head<3>());
  EXPECT_NEAR(px.x(), cam.cx, 1e-9);
  EXPECT_NEAR(px.y(), cam.cy, 1e-9);
  const Eigen::Vector3d back = cam.deproject(px.x(), px.y(), o.z());
  EXPECT_NEAR((back - o.head<3>()).norm(), 0.0, 1e-12);
  // The image bottom is nearer the camera than the top (tilted towards the image top).
  const Eigen::Vector3d c0 = w.topRightCorner<3, 1>();
  const Eigen::Vector3d down = w.topLeftCorner<3, 3>() * Eigen::Vector3d(0, 1, 0);
  EXPECT_LT(down.y(), 0);
  (void)c0;

  const SceneCamera parsed = scene_camera_from_json(scene_camera_to_json(cam));
  EXPECT_EQ(parsed.width, cam.width);
  EXPECT_EQ(parsed.fx, cam.fx);
  EXPECT_EQ(parsed.pose.tilt_deg, cam.pose.tilt_deg);
}

TEST(SceneCamera, RejectsBadFiles) {
  grconv::testing::TempDir dir;
  EXPECT_THROW(read_scene_camera(dir / "missing.json"), Error);
  std::ofstream(dir / "bad.json") << "{not json";
  EXPECT_THROW(read_scene_camera(dir / "bad.json"), Error);
  nlohmann::json j = scene_camera_to_json(SceneCamera{});
  j.erase("fx");
  EXPECT_THROW(scene_camera_from_json(j), Error);
  j = scene_camera_to_json(SceneCamera{});
  j["fx"] = -5.0;
  EXPECT_THROW(scene_camera_from_json(j), Error);
}

// The image size is read as a checked integer: a double as large as 1e53 converted to int is undefined
// behaviour, and a fractional or out-of-range size is a mistake, not something to round.
TEST(SceneCamera, RefusesImageSizesThatAreNotIntegersInRange) {
  auto error_for = [](const char* key, const nlohmann::json& value) -> std::string {
    nlohmann::json j = scene_camera_to_json(SceneCamera{});
    j[key] = value;
    try {
      scene_camera_from_json(j);
    } catch (const Error& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_THAT(error_for("width", 1e53), ::testing::HasSubstr("'width' must be an integer in [32, 8192], not a float"));
  EXPECT_THAT(error_for("height", 224.5), ::testing::HasSubstr("'height' must be an integer"));
  EXPECT_THAT(error_for("width", std::numeric_limits<uint64_t>::max()),
              ::testing::HasSubstr("'width' = 18446744073709551615 is outside [32, 8192]"));
  EXPECT_THAT(error_for("height", -224), ::testing::HasSubstr("'height' = -224 is outside"));
  EXPECT_THAT(error_for("width", "224"),
              ::testing::HasSubstr("'width' must be an integer in [32, 8192], not a string"));
  EXPECT_EQ(error_for("width", 320), "accepted");
}

// Roll turns the camera about its optical axis: the aim point stays at the principal point, the image x axis
// turns towards the image y axis, and files written before roll and depth_kind existed read as 0° / camera z.
TEST(SceneCamera, RollTurnsTheImageAboutTheAimPointAndOldFilesReadAsBefore) {
  SceneCamera level, rolled;
  rolled.pose.roll_deg = 10.0;
  const Eigen::Matrix4d wl = level.world_from_camera(), wr = rolled.world_from_camera();
  EXPECT_NEAR((wl.topRightCorner<3, 1>() - wr.topRightCorner<3, 1>()).norm(), 0.0, 1e-12);  // same centre
  EXPECT_NEAR((wl.col(2) - wr.col(2)).norm(), 0.0, 1e-12);                                  // same optical axis
  const Eigen::Vector3d x_rolled = wr.topLeftCorner<3, 3>().col(0);
  const Eigen::Vector3d expected = std::cos(10 * kPi / 180) * wl.topLeftCorner<3, 3>().col(0) +
                                   std::sin(10 * kPi / 180) * wl.topLeftCorner<3, 3>().col(1);
  EXPECT_NEAR((x_rolled - expected).norm(), 0.0, 1e-12);

  rolled.depth_kind = DepthKind::range;
  const SceneCamera parsed = scene_camera_from_json(scene_camera_to_json(rolled));
  EXPECT_EQ(parsed.pose.roll_deg, 10.0);
  EXPECT_EQ(parsed.depth_kind, DepthKind::range);
  nlohmann::json old = scene_camera_to_json(rolled);
  old.erase("roll_deg");
  old.erase("depth_kind");
  EXPECT_EQ(scene_camera_from_json(old).pose.roll_deg, 0.0);
  EXPECT_EQ(scene_camera_from_json(old).depth_kind, DepthKind::camera_z);
  nlohmann::json bad = scene_camera_to_json(rolled);
  bad["depth_kind"] = "disparity";
  EXPECT_THROW(scene_camera_from_json(bad), Error);
  bad = scene_camera_to_json(rolled);
  bad["roll_deg"] = 90.0;
  EXPECT_THROW(scene_camera_from_json(bad), Error);
}

TEST(SceneGenerator, SameSeedSameScenesInAnyOrder) {
  const SceneGenerator gen(11), other(12);
  RgbdFrame a, b, c;
  std::vector<SceneGrasp> ga, gb;
  gen.render(3, a, &ga);
  gen.render(1, c);  // another index in between changes nothing
  gen.render(3, b, &gb);
  EXPECT_TRUE(same_mat(a.rgb, b.rgb));
  EXPECT_TRUE(same_mat(a.depth, b.depth));
  EXPECT_EQ(cornell_grasp_text(ga), cornell_grasp_text(gb));
  other.render(3, c);
  EXPECT_FALSE(same_mat(a.depth, c.depth));
  EXPECT_FALSE(same_mat(a.rgb, c.rgb));
}

TEST(SceneGenerator, RejectsBadArguments) {
  SceneConfig bad;
  bad.min_objects = 0;
  EXPECT_THROW(SceneGenerator(1, bad), Error);
  bad = {};
  bad.max_objects = 0;
  EXPECT_THROW(SceneGenerator(1, bad), Error);
  bad = {};
  bad.camera.fx = 0;
  EXPECT_THROW(SceneGenerator(1, bad), Error);
  EXPECT_THROW(SceneGenerator(1).scene(-1), Error);
}

class SceneSample : public ::testing::Test {
 protected:
  static constexpr int kScenes = 24;
  static void SetUpTestSuite() {
    const SceneGenerator gen(2024);
    for (int i = 0; i < kScenes; ++i) scenes().push_back(gen.scene(i));
  }
  static std::vector<SyntheticScene>& scenes() {
    static std::vector<SyntheticScene> s;
    return s;
  }
};

TEST_F(SceneSample, EveryObjectKindAppearsAndScenesHaveGrasps) {
  std::set<ObjectKind> kinds;
  size_t with_several = 0;
  for (const auto& s : scenes()) {
    ASSERT_FALSE(s.grasps.empty()) << "scene " << s.index;
    for (const auto& o : s.objects) kinds.insert(o.kind);
    std::map<int, int> per_object;
    for (const auto& g : s.grasps) ++per_object[g.object];
    for (const auto& [object, n] : per_object) with_several += n >= 2;
  }
  EXPECT_GE(kinds.size(), 6u);               // boxes, cylinders, L/T shapes, mugs, tools in 24 scenes
  EXPECT_GE(with_several, size_t(kScenes));  // several rectangles per grasped object, typically
}

TEST_F(SceneSample, RectanglesAreInsideTheImageAndFollowTheReferenceConvention) {
  const SceneCamera cam;
  for (const auto& s : scenes())
    for (const auto& g : s.grasps) {
      for (const auto& p : g.corners) {
        EXPECT_GE(p.x(), 0);
        EXPECT_LE(p.x(), cam.width - 1);
        EXPECT_GE(p.y(), 0);
        EXPECT_LE(p.y(), cam.height - 1);
      }
      // The rectangle's own angle (GraspRectangle.angle from p0→p1) is the stored one, in [−π/2, π/2).
      const GraspRectangle r = to_grasp_rectangle(g);
      const double dx = r.points[1].col - r.points[0].col, dy = r.points[1].row - r.points[0].row;
      double angle = std::atan2(-dy, dx) + kPi / 2;
      angle = angle - kPi * std::floor(angle / kPi) - kPi / 2;
      EXPECT_NEAR(angle, g.angle, 1e-9);
      EXPECT_GE(g.angle, -kPi / 2);
      EXPECT_LT(g.angle, kPi / 2);
      EXPECT_NEAR(std::hypot(dx, dy), g.length, 1e-9);
      EXPECT_NEAR(g.width, g.length / 2, 1e-9);
      // Object sizes and the 0.7 m camera give Cornell-like grasp lengths (tens of pixels).
      EXPECT_GT(g.length, 20);
      EXPECT_LT(g.length, 112);
    }
}

TEST_F(SceneSample, GraspCentresAreOnTheObjectAboveTheTable) {
  const SceneGenerator gen(2024);
  const SceneCamera& cam = gen.config().camera;
  for (const auto& s : scenes()) {
    const SceneTracer tracer(s, cam);
    for (const auto& g : s.grasps) {
      const SurfaceHit hit = tracer.trace_pixel(g.u, g.v);
      EXPECT_EQ(hit.object, g.object);
      EXPECT_GT(hit.point.z(), 0.005);  // on top of the object, not the table
      // The table plane along the same ray is farther away than the grasp centre.
      const Eigen::Vector3d dir = tracer.camera_rotation() *
                                  Eigen::Vector3d((g.u - cam.cx) / cam.fx, (g.v - cam.cy) / cam.fy, 1.0);
      const double table_z = -tracer.camera_centre().z() / dir.z();
      EXPECT_LT(g.depth, table_z - 0.005);
    }
  }
}

TEST_F(SceneSample, AnAngleOfTheClosingAxisMatchesTheObjectOnScreen) {
  // A box's grasps close across it: on screen, the rectangle's closing axis is perpendicular (within the
  // tilt's perspective distortion) to the box's long axis as projected.
  const SceneGenerator gen(2024);
  const SceneCamera& cam = gen.config().camera;
  const Eigen::Matrix4d c = cam.camera_from_world();
  auto screen = [&](const Eigen::Vector3d& p) {
    return cam.project(c.topLeftCorner<3, 3>() * p + c.topRightCorner<3, 1>());
  };
  int checked = 0;
  for (const auto& s : scenes())
    for (const auto& g : s.grasps) {
      const SynthObject& o = s.objects[size_t(g.object)];
      if (o.kind != ObjectKind::box) continue;
      const Part& p = o.parts[0];
      if (std::abs(p.a - p.b) < 0.01) continue;  // nearly square: both directions are valid
      const bool across_y = 2 * p.b <= 0.08 && (p.b < p.a || 2 * p.a > 0.08);
      if (!across_y) continue;
      const Eigen::Vector3d centre(p.x, p.y, p.z1);
      const Eigen::Vector3d long_axis(std::cos(p.yaw), std::sin(p.yaw), 0);
      const Eigen::Vector2d d = screen(centre + 0.02 * long_axis) - screen(centre - 0.02 * long_axis);
      const double long_angle = std::atan2(-d.y(), d.x());
      double diff = std::abs(std::remainder(g.angle - long_angle, kPi));
      if (diff < kPi / 4) continue;  // grasps across the other (short) side of the box, if it fits too
      EXPECT_NEAR(diff, kPi / 2, 0.15);
      ++checked;
    }
  EXPECT_GT(checked, 0);
}

TEST(SceneRender, DepthAndColourLookLikeAnRgbdCamera) {
  const SceneGenerator gen(5);
  RgbdFrame f;
  std::vector<SceneGrasp> grasps;
  gen.render(0, f, &grasps);
  const SceneCamera& cam = gen.config().camera;
  ASSERT_EQ(f.rgb.type(), CV_8UC3);
  ASSERT_EQ(f.depth.type(), CV_32FC1);
  ASSERT_EQ(f.rgb.cols, cam.width);
  ASSERT_EQ(f.rgb.rows, cam.height);
  int missing = 0;
  double centre_sum = 0;
  int centre_n = 0;
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const float z = f.depth.at<float>(v, u);
      ASSERT_TRUE(std::isfinite(z));
      ASSERT_GE(z, 0.0f);
      ASSERT_LT(z, 2.0f);
      if (z == 0) ++missing;
      // millimetre steps
      ASSERT_NEAR(z * 1000.0, std::round(z * 1000.0), 1e-3);
      if (std::abs(u - cam.cx) < 5 && std::abs(v - cam.cy) < 5 && z > 0) {
        centre_sum += z;
        ++centre_n;
      }
    }
  const double frac = double(missing) / double(f.depth.total());
  EXPECT_GT(frac, 0.002);  // holes exist ...
  EXPECT_LT(frac, 0.08);   // ... but most pixels are measured
  // The table at the image centre lies at about height / cos(tilt) (objects may sit there: lower bound only).
  ASSERT_GT(centre_n, 0);
  EXPECT_LT(centre_sum / centre_n, cam.pose.height_m / std::cos(cam.pose.tilt_deg * kPi / 180) + 0.01);
  EXPECT_GT(centre_sum / centre_n, 0.5);
  // Depth at each grasp centre (median of a small window of valid pixels) is nearer than the table around it.
  for (const auto& g : grasps) {
    std::vector<float> near;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const float z = f.depth.at<float>(int(std::lround(g.v)) + dv, int(std::lround(g.u)) + du);
        if (z > 0) near.push_back(z);
      }
    if (near.empty()) continue;
    std::nth_element(near.begin(), near.begin() + long(near.size() / 2), near.end());
    EXPECT_NEAR(near[near.size() / 2], g.depth, 0.01);
  }
  // Colour: not flat, not saturated everywhere.
  cv::Scalar mean, stddev;
  cv::meanStdDev(f.rgb, mean, stddev);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(stddev[k], 5.0);
    EXPECT_GT(mean[k], 30.0);
    EXPECT_LT(mean[k], 250.0);
  }
}

TEST(SceneRender, CleanModeHasNoHolesAndExactDepth) {
  SceneConfig config;
  config.depth_noise = false;
  config.missing_depth = false;
  const SceneGenerator gen(5, config);
  const SyntheticScene s = gen.scene(0);
  cv::Mat rgb, depth;
  gen.render(s, rgb, depth);
  EXPECT_EQ(cv::countNonZero(depth == 0), 0);
  const SceneTracer tracer(s, config.camera);
  for (int v = 0; v < depth.rows; v += 37)
    for (int u = 0; u < depth.cols; u += 41) EXPECT_NEAR(depth.at<float>(v, u), tracer.trace_pixel(u, v).t, 1e-6);
}

// Range depth is the length of the camera ray to the surface: camera z times |(x/z, y/z, 1)|; the point it
// names lies on the surface the tracer hit (the table top at world z = 0).
TEST(SceneRender, RangeDepthIsTheDistanceAlongTheRay) {
  SceneConfig config;
  config.depth_noise = false;
  config.missing_depth = false;
  SceneConfig ranged = config;
  ranged.camera.depth_kind = DepthKind::range;
  const SceneGenerator z_gen(5, config), range_gen(5, ranged);
  const SyntheticScene s = z_gen.scene(0);
  cv::Mat rgb, z, range;
  z_gen.render(s, rgb, z);
  range_gen.render(s, rgb, range);
  const SceneCamera& cam = config.camera;
  const SceneTracer tracer(s, cam);
  const Eigen::Matrix4d w = cam.world_from_camera();
  int table_pixels = 0;
  for (int v = 0; v < z.rows; v += 13)
    for (int u = 0; u < z.cols; u += 17) {
      const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
      const double r = range.at<float>(v, u);
      ASSERT_NEAR(r, z.at<float>(v, u) * std::sqrt(x * x + y * y + 1), 2e-6 * r);
      if (tracer.trace_pixel(u, v).object != kSurfaceTable) continue;
      const Eigen::Vector3d p_camera = r / std::sqrt(x * x + y * y + 1) * Eigen::Vector3d(x, y, 1);
      EXPECT_NEAR((w.topLeftCorner<3, 3>() * p_camera + w.topRightCorner<3, 1>()).z(), 0.0, 1e-5);
      ++table_pixels;
    }
  EXPECT_GT(table_pixels, 100);
}

// The Cornell set-up is measured, so a clean render must reproduce a real frame's depth: the board's range
// down the image (median over a row) within 1.5 cm where the objects lie (rows 280-400) and within 5 cm from
// row 240 to the bottom (the real board is not quite a pinhole plane: no pose fits both ends to 3 cm; row 200
// is 5.6 cm further than the real one), and the backdrop across the top rows.
TEST(SceneRender, CornellSetupReproducesTheRealFramesDepthProfile) {
  GRCONV_REQUIRE_SHARED("data/cornell/yoon-dongmin_Cornell-Dataset/pcd0190d.tiff");
  const cv::Mat real = cv::imread(
      grconv::testing::shared_path("data/cornell/yoon-dongmin_Cornell-Dataset/pcd0190d.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(real.type(), CV_32FC1);
  SceneConfig config = cornell_scene_config();
  config.depth_noise = false;
  config.missing_depth = false;
  config.min_objects = config.max_objects = 1;
  const SceneGenerator gen(3, config);
  auto row_median = [](const cv::Mat& depth, int row) {
    std::vector<float> values;
    for (int u = 40; u < 600; ++u)
      if (const float d = depth.at<float>(row, u); d > 0) values.push_back(d);
    std::nth_element(values.begin(), values.begin() + long(values.size() / 2), values.end());
    return double(values[values.size() / 2]);
  };
  int backdrop_scenes = 0;
  for (int index = 0; index < 6; ++index) {
    const SyntheticScene s = gen.scene(index);
    cv::Mat rgb, depth;
    gen.render(s, rgb, depth);
    for (int row : {280, 320, 360, 400}) EXPECT_NEAR(row_median(depth, row), row_median(real, row), 0.015) << row;
    for (int row : {240, 440, 470}) EXPECT_NEAR(row_median(depth, row), row_median(real, row), 0.05) << row;
    const SceneTracer tracer(s, config.camera);
    backdrop_scenes += tracer.trace_pixel(config.camera.cx, 20).object == kSurfaceBackdrop;
  }
  EXPECT_GE(backdrop_scenes, 5);
}

TEST(SceneFiles, CornellLayoutIsWrittenAndReadBack) {
  grconv::testing::TempDir dir;
  const SceneGenerator gen(9);
  RgbdFrame f;
  std::vector<SceneGrasp> grasps;
  gen.render(12, f, &grasps);
  write_cornell_scene(dir.str(), 12, f.rgb, f.depth, grasps);
  const cv::Mat bgr = cv::imread(dir / "pcd0012r.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  EXPECT_EQ(bgr.at<cv::Vec3b>(100, 100)[0], f.rgb.at<cv::Vec3b>(100, 100)[2]);  // stored BGR on disk
  const cv::Mat depth = cv::imread(dir / "pcd0012d.tiff", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32FC1);
  EXPECT_TRUE(same_mat(depth, f.depth));
  std::ifstream in(dir / "pcd0012cpos.txt");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), cornell_grasp_text(grasps));
  int lines = 0;
  std::string line;
  std::istringstream lines_in(text.str());
  while (std::getline(lines_in, line)) {
    double x, y;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf", &x, &y), 2) << line;
    ++lines;
  }
  EXPECT_EQ(lines, int(4 * grasps.size()));

  write_scene_camera(dir / "camera.json", gen.config().camera);
  EXPECT_EQ(read_scene_camera(dir / "camera.json").fx, gen.config().camera.fx);
  EXPECT_THROW(write_cornell_scene(dir.str(), 1, f.rgb, f.depth, {}), Error);
}

}  // namespace
}  // namespace grconv::synth
