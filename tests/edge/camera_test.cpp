// Frame sources: replay listing, pacing, looping, frame limits, intrinsics, crops, and corrupt frames
// (unreadable image, wrong size, all-NaN depth) logged, counted and skipped.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "calib/calib_file.hpp"
#include "drivers/camera/file_replay.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/intrinsics_lookup.hpp"
#include "drivers/camera/synthetic/synthetic_source.hpp"
#include "drivers/camera/v4l2_source.hpp"
#include "edge_test_support.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

camera::SourceOptions quiet(double rate = 200, std::vector<std::string>* log = nullptr) {
  camera::SourceOptions o;
  o.rate_hz = rate;
  o.log = [log](const std::string& line) {
    if (log) log->push_back(line);
  };
  return o;
}

void write_scenes(const TempDir& dir, int count) {
  for (int i = 0; i < count; ++i) {
    cv::Mat rgb, depth;
    make_scene(uint32_t(i), rgb, depth);
    write_frame(dir.str(), "pcd" + std::to_string(1000 + i), rgb, depth);
  }
}

TEST(FrameReplay, ListsPairsInOrderAndReadsThem) {
  TempDir dir;
  write_scenes(dir, 3);
  std::ofstream(dir / "notes.txt") << "not a frame";
  const auto items = camera::list_frame_pairs(dir.str());
  ASSERT_EQ(items.size(), 3u);
  EXPECT_EQ(items[0].name, "pcd1000");
  EXPECT_EQ(items[2].name, "pcd1002");

  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
  camera::Frame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(source.next(f));
    EXPECT_EQ(f.sequence, uint64_t(i));
    EXPECT_EQ(f.name, items[size_t(i)].name);
    EXPECT_EQ(f.image.rgb.type(), CV_8UC3);
    EXPECT_EQ(f.image.depth.type(), CV_32FC1);
    EXPECT_EQ(f.image.rgb.size(), cv::Size(640, 480));
    EXPECT_EQ(f.crop.top, 128);  // the reference centre crop
    EXPECT_EQ(f.crop.left, 208);
    EXPECT_EQ(f.intrinsics.width, 640);
    EXPECT_GT(f.capture_wall_ns, 0);
  }
  EXPECT_FALSE(source.next(f)) << "plays once by default";
  EXPECT_EQ(source.delivered(), 3u);
  EXPECT_EQ(source.corrupt(), 0u);
}

TEST(FrameReplay, ColourComesOutInRgbOrder) {
  TempDir dir;
  cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(250, 10, 20)), depth(480, 640, CV_32FC1, cv::Scalar(0.6));
  write_frame(dir.str(), "a", rgb, depth);
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
  camera::Frame f;
  ASSERT_TRUE(source.next(f));
  EXPECT_EQ(f.image.rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(250, 10, 20));
  EXPECT_FLOAT_EQ(f.image.depth.at<float>(5, 5), 0.6f);
}

TEST(FrameReplay, LoopsUpToTheFrameLimit) {
  TempDir dir;
  write_scenes(dir, 2);
  auto o = quiet();
  o.max_frames = 5;  // implies looping
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), o);
  camera::Frame f;
  std::vector<std::string> names;
  while (source.next(f)) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"pcd1000", "pcd1001", "pcd1000", "pcd1001", "pcd1000"}));

  o.loop = false;
  camera::FileReplaySource once(camera::ReplayKind::files, dir.str(), o);
  int n = 0;
  while (once.next(f)) ++n;
  EXPECT_EQ(n, 2);
}

TEST(FrameReplay, PacesAtTheSetRate) {
  TempDir dir;
  write_scenes(dir, 1);
  auto o = quiet(20);
  o.max_frames = 6;
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), o);
  camera::Frame f;
  const auto t0 = std::chrono::steady_clock::now();
  int n = 0;
  while (source.next(f)) ++n;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, 6);
  EXPECT_GE(seconds, 5 / 20.0 - 0.01) << "6 frames at 20 Hz span 5 periods";
  EXPECT_LT(seconds, 2.0);
}

TEST(FrameReplay, StopWakesABlockedSource) {
  TempDir dir;
  write_scenes(dir, 1);
  auto o = quiet(0.05);  // one frame every 20 s
  o.loop = true;
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), o);
  camera::Frame f;
  ASSERT_TRUE(source.next(f));  // the first frame is due at once
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    source.stop();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(source.next(f));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  stopper.join();
}

TEST(FrameReplay, CorruptFramesAreLoggedCountedAndSkipped) {
  TempDir dir;
  write_scenes(dir, 2);  // pcd1000, pcd1001 are good
  // Unreadable colour image.
  std::ofstream(dir / "pcd1002r.png") << "this is not a PNG";
  {
    cv::Mat rgb, depth;
    make_scene(5, rgb, depth);
    cv::imwrite(dir / "pcd1002d.tiff", depth);
    // Wrong size.
    cv::Mat small_rgb, small_depth;
    cv::resize(rgb, small_rgb, cv::Size(320, 240));
    cv::resize(depth, small_depth, cv::Size(320, 240));
    write_frame(dir.str(), "pcd1003", small_rgb, small_depth);
    // Depth all NaN.
    write_frame(dir.str(), "pcd1004", rgb, cv::Mat(480, 640, CV_32FC1, cv::Scalar(NAN)));
    // Depth and colour of different sizes.
    write_frame(dir.str(), "pcd1005", rgb, small_depth);
  }
  {
    cv::Mat rgb, depth;
    make_scene(9, rgb, depth);
    write_frame(dir.str(), "pcd1006", rgb, depth);  // good again
  }
  std::vector<std::string> log;
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet(200, &log));
  camera::Frame f;
  std::vector<std::pair<uint64_t, std::string>> got;
  while (source.next(f)) got.emplace_back(f.sequence, f.name);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], (std::pair<uint64_t, std::string>{0, "pcd1000"}));
  EXPECT_EQ(got[1], (std::pair<uint64_t, std::string>{1, "pcd1001"}));
  EXPECT_EQ(got[2], (std::pair<uint64_t, std::string>{6, "pcd1006"})) << "skipped frames leave gaps";
  EXPECT_EQ(source.corrupt(), 4u);
  EXPECT_EQ(source.delivered(), 3u);
  std::string all;
  for (const auto& l : log) all += l + "\n";
  EXPECT_NE(all.find("pcd1002r.png"), std::string::npos) << all;
  EXPECT_NE(all.find("size 320x240, expected 640x480"), std::string::npos) << all;
  EXPECT_NE(all.find("no valid pixel"), std::string::npos) << all;
  EXPECT_NE(all.find("does not match colour"), std::string::npos) << all;
  EXPECT_NE(source.last_problem().find("frame 5"), std::string::npos) << source.last_problem();
}

TEST(FrameReplay, AllCorruptIsAnError) {
  TempDir dir;
  std::ofstream(dir / "xr.png") << "garbage";
  std::ofstream(dir / "xd.tiff") << "garbage";
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
  camera::Frame f;
  EXPECT_THROW(source.next(f), Error);
}

TEST(FrameReplay, OtherDepthFormats) {
  TempDir dir;
  cv::Mat rgb(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)), bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(dir / "a_rgb.png", bgr);
  cv::imwrite(dir / "a_depth.png", cv::Mat(240, 320, CV_16UC1, cv::Scalar(750)));  // mm
  cv::imwrite(dir / "b_rgb.png", bgr);
  write_npy(dir / "b_depth.npy", Tensor({240, 320}, 0.5f));
  const auto items = camera::list_frame_pairs(dir.str());
  ASSERT_EQ(items.size(), 2u);
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
  camera::Frame f;
  ASSERT_TRUE(source.next(f));
  EXPECT_NEAR(f.image.depth.at<float>(10, 10), 0.75f, 1e-6);
  ASSERT_TRUE(source.next(f));
  EXPECT_FLOAT_EQ(f.image.depth.at<float>(10, 10), 0.5f);
}

TEST(FrameReplay, EmptyFolderAndBadSpecs) {
  TempDir dir;
  EXPECT_THROW(camera::list_frame_pairs(dir.str()), Error);
  EXPECT_THROW(camera::list_frame_pairs(dir / "missing"), Error);
  EXPECT_THROW(camera::open_source("replay:", quiet()), Error);
  EXPECT_THROW(camera::open_source("webcam", quiet()), Error);
  // The scene generator is not an edge-node source: the message says how to replay its scenes instead.
  try {
    camera::open_source("synthetic:3", quiet());
    ADD_FAILURE() << "synthetic: opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--source cornell:DIR"), std::string::npos) << e.what();
  }
  EXPECT_THROW(camera::parse_crop_mode("middle"), Error);
  auto o = quiet();
  o.rate_hz = -1;
  write_scenes(dir, 1);
  EXPECT_THROW(camera::open_source("replay:" + dir.str(), o), Error);
}

TEST(FrameReplay, IntrinsicsFromTheFolderOrNominal) {
  TempDir dir;
  write_scenes(dir, 1);
  {
    camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
    camera::Frame f;
    ASSERT_TRUE(source.next(f));
    EXPECT_DOUBLE_EQ(f.intrinsics.fx, 525.0);
    EXPECT_DOUBLE_EQ(f.intrinsics.cx, 319.5);
  }
  calib::IntrinsicsResult r;
  r.camera.width = 640;
  r.camera.height = 480;
  r.camera.fx = 600;
  r.camera.fy = 601;
  r.camera.cx = 320;
  r.camera.cy = 241;
  r.views = 5;
  calib::write_intrinsics(dir / "intrinsics.json", r);
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), quiet());
  camera::Frame f;
  ASSERT_TRUE(source.next(f));
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 600.0);
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 241.0);
}

TEST(FrameReplay, FramesOfAnotherSizeThanTheIntrinsicsAreCorrupt) {
  TempDir dir;
  write_scenes(dir, 2);
  calib::IntrinsicsResult r;
  r.camera.width = 1280;
  r.camera.height = 720;
  r.camera.fx = r.camera.fy = 900;
  r.camera.cx = 640;
  r.camera.cy = 360;
  r.views = 3;
  calib::write_intrinsics(dir / "cam.json", r);
  auto o = quiet();
  o.intrinsics_path = dir / "cam.json";
  camera::FileReplaySource source(camera::ReplayKind::files, dir.str(), o);
  camera::Frame f;
  EXPECT_THROW(source.next(f), Error) << "every frame is 640x480";
  EXPECT_EQ(source.corrupt(), 2u);
}

TEST(FrameReplay, CropModes) {
  EXPECT_EQ(camera::choose_crop(camera::CropMode::automatic, false, 480, 640, 224, std::nullopt).left, 208);
  const CropWindow jac = camera::choose_crop(camera::CropMode::automatic, true, 1024, 1024, 224, std::nullopt);
  EXPECT_EQ(jac.size, 1024);
  EXPECT_EQ(jac.top, 0);
  EXPECT_THROW(camera::choose_crop(camera::CropMode::full, false, 480, 640, 224, std::nullopt), Error);
  const CropWindow gt{10, 20, 224};
  EXPECT_EQ(camera::choose_crop(camera::CropMode::dataset, false, 480, 640, 224, gt).left, 20);
}

TEST(CornellReplay, SharedSamplesWithGroundTruthCrop) {
  GRCONV_REQUIRE_SHARED("data/cornell");
  auto o = quiet();
  o.crop = camera::CropMode::dataset;
  camera::FileReplaySource source(camera::ReplayKind::cornell, shared_path("data/cornell"), o);
  ASSERT_GT(source.size(), 0u);
  camera::Frame f;
  ASSERT_TRUE(source.next(f));
  EXPECT_EQ(f.image.rgb.size(), cv::Size(640, 480));
  EXPECT_EQ(f.crop.size, 224);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 525.0);  // nominal Kinect
  EXPECT_TRUE(f.name.starts_with("pcd")) << f.name;
}

TEST(JacquardReplay, SharedSamplesUseTheFullFrame) {
  GRCONV_REQUIRE_SHARED("data/jacquard/SteveHao74_ggcnn_shahao/Jacquard_Samples/Samples");
  camera::FileReplaySource source(camera::ReplayKind::jacquard,
                                  shared_path("data/jacquard/SteveHao74_ggcnn_shahao/Jacquard_Samples/Samples"),
                                  quiet());
  camera::Frame f;
  ASSERT_TRUE(source.next(f));
  EXPECT_EQ(f.image.rgb.size(), cv::Size(1024, 1024));
  EXPECT_EQ(f.crop.size, 1024);
}

TEST(SyntheticSource, RendersScenesWithTheGeneratorsCamera) {
  auto o = quiet(100);
  o.max_frames = 2;
  auto source = camera::make_synthetic_source(3, o);
  camera::Frame f;
  ASSERT_TRUE(source->next(f));
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(f.name, "scene0");
  EXPECT_EQ(f.image.rgb.type(), CV_8UC3);
  EXPECT_EQ(f.image.depth.type(), CV_32FC1);
  EXPECT_EQ(f.image.rgb.cols, f.intrinsics.width);
  EXPECT_GT(f.intrinsics.fx, 0);
  const cv::Mat first = f.image.depth.clone();
  ASSERT_TRUE(source->next(f));
  EXPECT_EQ(f.name, "scene1");
  EXPECT_FALSE(source->next(f));
  // Deterministic: the same seed renders the same scene.
  auto again = camera::make_synthetic_source(3, o);
  ASSERT_TRUE(again->next(f));
  EXPECT_EQ(cv::norm(first, f.image.depth, cv::NORM_INF), 0.0);
}

TEST(V4l2Source, MissingDeviceIsAClearError) {
  try {
    camera::V4l2Source source("/dev/grconv-no-such-video", quiet());
    ADD_FAILURE() << "opened a device that does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/grconv-no-such-video"), std::string::npos) << e.what();
  }
}

// VIDIOC_QUERYCAP: the node captures video (with streaming I/O, which V4l2Source needs).
bool is_capture_device(const char* path) {
  const int fd = ::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    ADD_FAILURE() << path << " exists but cannot be opened: " << std::strerror(errno);
    return false;
  }
  v4l2_capability cap{};
  const bool queried = ::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0;
  ::close(fd);
  if (!queried) return false;  // not a V4L2 device at all
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  return (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
}

TEST(V4l2Source, CapturesWhenADeviceExists) {
  if (!std::filesystem::exists("/dev/video0")) GTEST_SKIP() << "no /dev/video0 on this machine";
  // A V4L2 node that is not a capture device (a metadata or output node) means no camera here; asked of the
  // driver first, so that any error from the source below is a failure.
  if (!is_capture_device("/dev/video0")) GTEST_SKIP() << "/dev/video0 is not a video capture device";
  auto o = quiet(30);
  o.max_frames = 2;
  auto source = std::make_unique<camera::V4l2Source>("/dev/video0", o);
  camera::Frame f;
  ASSERT_TRUE(source->next(f));
  EXPECT_EQ(f.image.rgb.type(), CV_8UC3);
  EXPECT_TRUE(f.image.depth.empty());
  EXPECT_FALSE(source->has_depth());
}

}  // namespace
}  // namespace grconv::testing
