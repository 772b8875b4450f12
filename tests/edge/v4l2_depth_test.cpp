// A V4L2 camera with a separate Z16 depth node (drivers/camera/v4l2_depth.hpp, v4l2_stream.hpp): the spec
// parser, Z16 buffers as metres, the pairing of the two streams by stamp, and the RGB-D calibration file. No
// camera here: the device path is tested for its errors; capture with a real camera is the colour source's path.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "calib/calib_file.hpp"
#include "common/shared_data.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/v4l2_depth.hpp"
#include "drivers/camera/v4l2_stream.hpp"
#include "model/base/error.hpp"

namespace grconv::testing {
namespace {

using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(V4l2Spec, ColourOnlyAndTheDefaultDevice) {
  const auto s = camera::parse_v4l2_source("/dev/video4@1280x720");
  EXPECT_EQ(s.colour.device, "/dev/video4");
  EXPECT_EQ(s.colour.width, 1280);
  EXPECT_EQ(s.colour.height, 720);
  EXPECT_FALSE(s.depth.has_value());
  const auto d = camera::parse_v4l2_source("");
  EXPECT_EQ(d.colour.device, "/dev/video0");
  EXPECT_EQ(d.colour.width, 640);
  EXPECT_EQ(d.colour.height, 480);
}

TEST(V4l2Spec, ColourPlusDepth) {
  const auto s = camera::parse_v4l2_source("/dev/video2+/dev/video0");
  EXPECT_EQ(s.colour.device, "/dev/video2");
  ASSERT_TRUE(s.depth.has_value());
  EXPECT_EQ(s.depth->device, "/dev/video0");
  EXPECT_EQ(s.depth->width, 640);
  const auto sized = camera::parse_v4l2_source("/dev/video2@640x480+/dev/video0@848x480");
  EXPECT_EQ(sized.colour.width, 640);
  ASSERT_TRUE(sized.depth.has_value());
  EXPECT_EQ(sized.depth->device, "/dev/video0");
  EXPECT_EQ(sized.depth->width, 848);
  EXPECT_EQ(sized.depth->height, 480);
}

TEST(V4l2Spec, BadFormsAreClearErrors) {
  for (const char* bad : {"/dev/video2+", "+/dev/video0", "/dev/a+/dev/b+/dev/c", "/dev/video0+/dev/video0",
                          "/dev/video0@640", "/dev/video0@640x480x3", "/dev/video0@0x480", "/dev/video0@-640x480",
                          "@640x480", "/dev/video0@640x480+/dev/video1@big"}) {
    const std::string why = error_of([&] { camera::parse_v4l2_source(bad); });
    EXPECT_FALSE(why.empty()) << bad << " was accepted";
    EXPECT_NE(why.find("v4l2 source"), std::string::npos) << why;
  }
}

TEST(V4l2Depth, Z16UnitsBecomeMetresAndZeroStaysMissing) {
  // 3x2 frame, rows 8 bytes apart (2 bytes of padding): little-endian 1000, 0, 65535 / 1, 258, 500.
  const std::vector<uint8_t> buffer = {0xE8, 0x03, 0x00, 0x00, 0xFF, 0xFF, 0xAA, 0xAA,
                                       0x01, 0x00, 0x02, 0x01, 0xF4, 0x01, 0xAA, 0xAA};
  cv::Mat m;
  ASSERT_EQ(camera::z16_to_metres(buffer.data(), buffer.size(), 3, 2, 8, 0.001, m), "");
  ASSERT_EQ(m.type(), CV_32FC1);
  ASSERT_EQ(m.cols, 3);
  ASSERT_EQ(m.rows, 2);
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 1.0f);
  EXPECT_EQ(m.at<float>(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(m.at<float>(0, 2), 65.535f);
  EXPECT_FLOAT_EQ(m.at<float>(1, 0), 0.001f);
  EXPECT_FLOAT_EQ(m.at<float>(1, 1), 0.258f);
  EXPECT_FLOAT_EQ(m.at<float>(1, 2), 0.5f);
  // Another scale (a D4xx with depth units of 100 µm), and the packed stride (0).
  ASSERT_EQ(camera::z16_to_metres(buffer.data(), 6, 3, 1, 0, 0.0001, m), "");
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 0.1f);
  EXPECT_EQ(m.at<float>(0, 1), 0.0f);
}

TEST(V4l2Depth, ShortOrBadBuffersAreRefused) {
  const std::vector<uint8_t> buffer(15, 0);
  cv::Mat m;
  EXPECT_NE(camera::z16_to_metres(buffer.data(), 13, 3, 2, 8, 0.001, m).find("short"), std::string::npos);
  EXPECT_NE(camera::z16_to_metres(buffer.data(), buffer.size(), 4, 1, 6, 0.001, m), "");  // stride < row
  EXPECT_NE(camera::z16_to_metres(buffer.data(), buffer.size(), 2, 2, 0, 0.0, m), "");    // scale
  EXPECT_NE(camera::z16_to_metres(nullptr, 0, 2, 2, 0, 0.001, m), "");
  // The last row needs no padding after it.
  EXPECT_EQ(camera::z16_to_metres(buffer.data(), 14, 3, 2, 8, 0.001, m), "");
}

TEST(V4l2Pairing, StampsWithinToleranceDropTheOlderOtherwise) {
  const int64_t ms = 1'000'000;
  EXPECT_EQ(camera::match_stamps(100 * ms, 100 * ms, 16 * ms), camera::StampMatch::pair);
  EXPECT_EQ(camera::match_stamps(100 * ms, 116 * ms, 16 * ms), camera::StampMatch::pair);
  EXPECT_EQ(camera::match_stamps(116 * ms, 100 * ms, 16 * ms), camera::StampMatch::pair);
  EXPECT_EQ(camera::match_stamps(100 * ms, 117 * ms, 16 * ms), camera::StampMatch::drop_colour);
  EXPECT_EQ(camera::match_stamps(117 * ms, 100 * ms, 16 * ms), camera::StampMatch::drop_depth);
  EXPECT_EQ(camera::pairing_tolerance_ns(30), 16'666'666);
  EXPECT_EQ(camera::pairing_tolerance_ns(0), 16'666'666);  // no rate: a 30 Hz camera
  EXPECT_EQ(camera::pairing_tolerance_ns(10), 50 * ms);
}

json intrinsics_json(int w, int h, double f) {
  return {{"width_px", w}, {"height_px", h}, {"fx_px", f}, {"fy_px", f}, {"cx_px", w / 2.0}, {"cy_px", h / 2.0}};
}

// A D435 at 640x480 colour and 848x480 depth, the colour camera 15 mm to the depth camera's right.
json d435_calibration() {
  json colour = intrinsics_json(640, 480, 615.0);
  colour["distortion"] = {{"model", "opencv_k1k2p1p2k3"}, {"coefficients", {0.0, 0.0, 0.0, 0.0, 0.0}}};
  return {{"type", "grconv.rgbd_calibration"},
          {"version", 1},
          {"colour", colour},
          {"depth", intrinsics_json(848, 480, 425.0)},
          {"depth_to_colour",
           {{"rotation", {0.99999, 0.0044, 0.0, -0.0044, 0.99999, 0.0, 0.0, 0.0, 1.0}},
            {"translation_m", {0.0148, 0.0002, 0.0003}}}}};
}

std::string write(const TempDir& dir, const json& j, const std::string& name = "cam.json") {
  const std::string path = dir / name;
  std::ofstream(path) << j.dump(2);
  return path;
}

TEST(V4l2Calibration, AGoodFileGivesBothCamerasAndTheExtrinsics) {
  TempDir dir;
  const camera::DepthToColour c = camera::read_depth_to_colour(write(dir, d435_calibration()), 0.001);
  EXPECT_EQ(c.colour.width, 640);
  EXPECT_EQ(c.colour.height, 480);
  EXPECT_DOUBLE_EQ(c.colour.fx, 615.0);
  EXPECT_EQ(c.depth.width, 848);
  EXPECT_DOUBLE_EQ(c.depth.cx, 424.0);
  EXPECT_DOUBLE_EQ(c.depth_scale, 0.001);
  EXPECT_DOUBLE_EQ(c.colour_T_depth.translation().x(), 0.0148);
  // Row-major: the second number is row 0, column 1.
  EXPECT_DOUBLE_EQ(c.colour_T_depth.linear()(0, 1), 0.0044);
  EXPECT_DOUBLE_EQ(c.colour_T_depth.linear()(1, 0), -0.0044);
}

TEST(V4l2Calibration, BadFilesAreClearErrorsNamingTheProblem) {
  TempDir dir;
  struct Case {
    const char* what;
    std::function<void(json&)> damage;
    const char* expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"wrong type", [](json& j) { j["type"] = "grconv.camera_intrinsics"; }, "not a grconv.rgbd_calibration"},
      {"no colour", [](json& j) { j.erase("colour"); }, "'colour'"},
      {"no depth", [](json& j) { j.erase("depth"); }, "'depth'"},
      {"no extrinsics", [](json& j) { j.erase("depth_to_colour"); }, "'depth_to_colour'"},
      {"no depth fx", [](json& j) { j["depth"].erase("fx_px"); }, "fx_px"},
      {"no colour width", [](json& j) { j["colour"].erase("width_px"); }, "width_px"},
      {"no rotation", [](json& j) { j["depth_to_colour"].erase("rotation"); }, "rotation"},
      {"rotation of 8", [](json& j) { j["depth_to_colour"]["rotation"].erase(8); }, "9 numbers"},
      {"translation of 4", [](json& j) { j["depth_to_colour"]["translation_m"].push_back(0.0); }, "3 numbers"},
      {"distortion of 4", [](json& j) { j["colour"]["distortion"]["coefficients"].erase(4); }, "5 numbers"},
      {"string fx", [](json& j) { j["colour"]["fx_px"] = "615"; }, "fx_px"},
      {"float width", [](json& j) { j["depth"]["width_px"] = 848.5; }, "width_px"},
      {"negative focal", [](json& j) { j["depth"]["fy_px"] = -425.0; }, "depth"},
      {"not a rotation", [](json& j) { j["depth_to_colour"]["rotation"][0] = 2.0; }, "not a rotation"},
      {"a reflection", [](json& j) { j["depth_to_colour"]["rotation"][8] = -1.0; }, "not a rotation"},
      {"millimetres", [](json& j) { j["depth_to_colour"]["translation_m"][0] = 14.8; }, "over 1 m"},
      {"depth distortion",
       [](json& j) {
         j["depth"]["distortion"] = {{"model", "opencv_k1k2p1p2k3"}, {"coefficients", {0.1, 0.0, 0.0, 0.0, 0.0}}};
       },
       "distortion"},
  };
  for (const Case& c : cases) {
    json j = d435_calibration();
    c.damage(j);
    const std::string path = write(dir, j);
    const std::string why = error_of([&] { camera::read_depth_to_colour(path, 0.001); });
    EXPECT_NE(why.find(path), std::string::npos) << c.what << ": " << why;
    EXPECT_NE(why.find(c.expected), std::string::npos) << c.what << ": " << why;
  }
  // Non-finite values: JSON has no literal for them, so a writer that emits one writes invalid JSON, or null.
  std::ofstream(dir / "inf.json") << "{\"type\": \"grconv.rgbd_calibration\", \"version\": 1, \"colour\": "
                                  << intrinsics_json(640, 480, 615.0).dump() << ", \"depth\": {\"width_px\": 848, "
                                  << "\"height_px\": 480, \"fx_px\": Infinity}}";
  EXPECT_NE(error_of([&] { camera::read_depth_to_colour(dir / "inf.json", 0.001); }).find("not valid JSON"),
            std::string::npos);
  json nulled = d435_calibration();
  nulled["depth_to_colour"]["translation_m"][1] = nullptr;  // what nlohmann writes for a NaN
  const std::string nulled_path = write(dir, nulled, "null.json");
  EXPECT_NE(error_of([&] { camera::read_depth_to_colour(nulled_path, 0.001); }).find("translation_m"),
            std::string::npos);
  // A number beyond double's range (inf once read) is refused too, whichever layer notices.
  std::string overflow = d435_calibration().dump();
  overflow.replace(overflow.find("0.0148"), 6, "1e400");
  std::ofstream(dir / "overflow.json") << overflow;
  const std::string overflow_why = error_of([&] { camera::read_depth_to_colour(dir / "overflow.json", 0.001); });
  EXPECT_NE(overflow_why.find(dir / "overflow.json"), std::string::npos) << overflow_why;
  EXPECT_NE(error_of([&] { camera::read_depth_to_colour(dir / "absent.json", 0.001); }).find("cannot open"),
            std::string::npos);
}

TEST(V4l2Source, TwoMissingDevicesAreAClearErrorNamingTheColourDevice) {
  TempDir dir;
  camera::SourceOptions o;
  o.log = [](const std::string&) {};
  o.depth_calibration_path = write(dir, d435_calibration());
  const std::string why = error_of(
      [&] { camera::open_source("v4l2:/dev/grconv-no-such-video+/dev/grconv-no-such-depth", o); });
  EXPECT_NE(why.find("/dev/grconv-no-such-video"), std::string::npos) << why;
}

TEST(V4l2Source, ADepthDeviceWithoutACalibrationFileIsRefusedBeforeOpening) {
  camera::SourceOptions o;
  o.log = [](const std::string&) {};
  const std::string why = error_of([&] { camera::open_source("v4l2:/dev/video2+/dev/video0", o); });
  EXPECT_NE(why.find("--depth-calibration"), std::string::npos) << why;
  EXPECT_NE(error_of([&] { camera::open_source("v4l2:/dev/video2+", o); }).find("v4l2 source"), std::string::npos);
}

}  // namespace
}  // namespace grconv::testing
