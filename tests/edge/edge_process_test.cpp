// Acceptance: grconv-edge and its subscribers as separate processes over the loopback DDS configuration.
//  - the grasps received equal what `grconv infer` computes for the same frames;
//  - a subscriber started before the publisher loses nothing; one killed and restarted loses only the frames
//    published while it was gone;
//  - corrupt frames are skipped and counted in the status topic;
//  - SIGTERM stops the node cleanly; bad arguments give a one-line error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/dds_subscribers.hpp"
#include "edge_test_support.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/tools/io/reference_weights.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

class EdgeProcess : public ProgramTest {
 protected:
  std::string frames = dir / "frames";
  std::string model;

  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-edge", "grconv-echo", "grconv"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    model = write_test_model(dir.str(), model_kind());
    std::filesystem::create_directories(frames);
  }
  virtual ModelKind model_kind() const { return ModelKind::float32; }

  void add_frames(int count, uint32_t seed0 = 100) { write_scene_frames(frames, count, seed0); }

  struct Counts {
    uint64_t captured = 0, published = 0, dropped = 0, corrupt = 0;
  };
  // The summary line grconv-edge prints when it ends.
  static Counts final_counts(const Process& edge) {
    Counts c;
    const std::string err = edge.err();
    const auto at = err.rfind("frames captured");
    if (at == std::string::npos) {
      ADD_FAILURE() << "no summary line in: " << err;
      return c;
    }
    const auto line_start = err.rfind('\n', at);
    unsigned long long cap = 0, pub = 0, drop = 0, bad = 0;
    std::sscanf(err.c_str() + (line_start == std::string::npos ? 0 : line_start + 1),
                "grconv-edge: %llu frames captured, %llu published, %llu dropped, %llu corrupt", &cap, &pub, &drop,
                &bad);
    return {cap, pub, drop, bad};
  }

  static size_t line_count(const Process& p) {
    const std::string out = p.out();
    return size_t(std::count(out.begin(), out.end(), '\n'));
  }

  // `grconv infer` on one frame file pair: its grasps.json.
  json infer(const std::string& model_path, const std::string& rgb, const std::string& depth, int grasps) {
    static int n = 0;
    const std::string out = dir / ("infer" + std::to_string(n++));
    std::string log;
    const int code = run_program({program("grconv"), "infer", "--model", model_path, "--rgb", rgb, "--depth", depth,
                                  "--out", out, "--grasps", std::to_string(grasps)},
                                 dir.str(), &log);
    EXPECT_EQ(code, 0) << log;
    std::ifstream f(out + "/grasps.json");
    return json::parse(f);
  }

  // The arrays a subscriber received equal `grconv infer` on the frames they name.
  void expect_matches_infer(const std::vector<json>& arrays, const std::string& model_path, int grasps,
                            const std::string& rgb_dir, const std::string& rgb_suffix,
                            const std::string& depth_suffix) {
    for (const json& a : arrays) {
      const std::string stem = a["source_frame"];
      const std::string rgb = rgb_dir + "/" + stem + rgb_suffix, depth = rgb_dir + "/" + stem + depth_suffix;
      const json ref = infer(model_path, rgb, depth, grasps);
      const json& got = a["grasps"];
      ASSERT_EQ(got.size(), ref["grasps"].size()) << stem;
      EXPECT_EQ(a["roi_x"], ref["crop"]["left"]) << stem;
      EXPECT_EQ(a["roi_y"], ref["crop"]["top"]) << stem;
      for (size_t i = 0; i < got.size(); ++i) {
        const json& g = got[i];
        const json& r = ref["grasps"][i];
        EXPECT_NEAR(g["u"].get<double>(), r["frame_col"].get<double>(), 1e-3) << stem << " grasp " << i;
        EXPECT_NEAR(g["v"].get<double>(), r["frame_row"].get<double>(), 1e-3) << stem << " grasp " << i;
        EXPECT_NEAR(g["angle"].get<double>(), r["angle"].get<double>(), 1e-6) << stem << " grasp " << i;
        EXPECT_NEAR(g["width_px"].get<double>(), r["length"].get<double>(), 1e-4) << stem << " grasp " << i;
        EXPECT_NEAR(g["quality"].get<double>(), r["quality"].get<double>(), 1e-6) << stem << " grasp " << i;
        if (g["depth_valid"].get<bool>()) {
          EXPECT_GT(g["z"].get<double>(), 0.2);
          EXPECT_LT(g["z"].get<double>(), 2.0);
        }
      }
    }
  }
};

// The tests where the model's arithmetic matters, over both the float and the int8 path of grconv-edge.
class EdgeProcessOnModel : public EdgeProcess, public ::testing::WithParamInterface<ModelKind> {
 protected:
  ModelKind model_kind() const override { return GetParam(); }
};
INSTANTIATE_TEST_SUITE_P(Models, EdgeProcessOnModel, ::testing::Values(ModelKind::float32, ModelKind::int8),
                         model_kind_name);

TEST_P(EdgeProcessOnModel, GraspsMatchGrconvInferAndAnEarlySubscriberMissesNothing) {
  add_frames(4);
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();  // up before the publisher
  auto edge = start("grconv-edge",
                    {"--source", "replay:" + frames, "--model", model, "--rate", "2", "--once", "--grasps", "3"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err();
  const Counts c = final_counts(*edge);
  ASSERT_EQ(c.captured, 4u) << edge->err();
  ASSERT_EQ(c.published + c.dropped, 4u) << edge->err();
  if (c.published < 4) {  // inference slower than the camera on a loaded machine: the subscriber waits for fewer
    echo->signal(SIGTERM);
  }
  ASSERT_EQ(echo->wait(30s), 0) << echo->err();
  const auto arrays = json_lines(echo->out());
  ASSERT_EQ(arrays.size(), c.published) << "the subscriber started first received every published array";
  for (size_t i = 0; i < arrays.size(); ++i) {
    const uint64_t f = arrays[i]["frame_number"];
    EXPECT_EQ(arrays[i]["source_frame"], "frame" + std::to_string(10 + f) + "_");
    if (i > 0) {
      EXPECT_GT(f, arrays[i - 1]["frame_number"].get<uint64_t>());
    }
    EXPECT_EQ(arrays[i]["image_width"], 640);
    EXPECT_GT(arrays[i]["latency"]["total_ms"].get<double>(), 0);
    EXPECT_GT(arrays[i]["grasps"].size(), 0u) << "the random model's Q bias should give peaks";
  }
  expect_matches_infer(arrays, model, 3, frames, "r.png", "d.tiff");
}

TEST_F(EdgeProcess, ReferenceCheckpointOnCornellSamplesMatchesGrconvInfer) {
  GRCONV_REQUIRE_SHARED("models/grconvnet3_cornell_rgbd_ch16/weights.npz");
  GRCONV_REQUIRE_SHARED("data/cornell/yoon-dongmin_Cornell-Dataset");
  const std::string ch16 = dir / "reference_ch16.grcv";
  write_model_file(ch16, make_float_model_file(
                             read_weights_npz(shared_path("models/grconvnet3_cornell_rgbd_ch16/weights.npz"))));
  const std::string cornell = shared_path("data/cornell/yoon-dongmin_Cornell-Dataset");
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
  // The dataset crop (centred on the ground truth) is what `grconv infer` picks when a cpos file is beside the image.
  auto edge = start("grconv-edge", {"--source", "cornell:" + cornell, "--model", ch16, "--rate", "1", "--frames", "2",
                                    "--once", "--crop", "dataset", "--grasps", "1"});
  ASSERT_EQ(edge->wait(300s), 0) << edge->err();
  const uint64_t published = final_counts(*edge).published;
  EXPECT_TRUE(eventually([&] { return line_count(*echo) >= published; }, 30s)) << echo->out();
  echo->signal(SIGTERM);
  ASSERT_EQ(echo->wait(10s), 0) << echo->err();
  const auto arrays = json_lines(echo->out());
  ASSERT_GE(arrays.size(), 1u) << edge->err();
  for (const json& a : arrays) EXPECT_EQ(a["grasps"].size(), 1u) << "the trained network finds a grasp";
  expect_matches_infer(arrays, ch16, 1, cornell, "r.png", "d.tiff");
}

// The bundled int8 model end to end over real processes: grconv-edge on the sample scenes publishes over DDS,
// a separate subscriber receives every array, and each equals what `grconv infer` computes with that model.
TEST_F(EdgeProcess, BundledInt8ModelOnTheSampleScenesMatchesGrconvInfer) {
  const std::string bundled = std::string(GRCONV_SOURCE_DIR) + "/models/default_int8.grcv";
  const std::string scenes = std::string(GRCONV_SOURCE_DIR) + "/scenes";
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "2", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
  // The dataset crop (around the ground truth in the cpos files) is what `grconv infer` picks beside them.
  auto edge = start("grconv-edge", {"--source", "cornell:" + scenes, "--model", bundled, "--rate", "2", "--frames", "2",
                                    "--once", "--crop", "dataset", "--grasps", "2"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err();
  const Counts c = final_counts(*edge);
  ASSERT_EQ(c.captured, 2u) << edge->err();
  if (c.published < 2) echo->signal(SIGTERM);  // a loaded machine dropped a frame: fewer to wait for
  ASSERT_EQ(echo->wait(30s), 0) << echo->err();
  const auto arrays = json_lines(echo->out());
  ASSERT_EQ(arrays.size(), c.published);
  ASSERT_GE(arrays.size(), 1u);
  EXPECT_NE(edge->err().find("int8"), std::string::npos) << "the node says it runs the int8 model: " << edge->err();
  for (const json& a : arrays) {
    ASSERT_GE(a["grasps"].size(), 1u) << "the trained model finds a grasp on " << a["source_frame"];
    EXPECT_TRUE(a["grasps"][0]["depth_valid"].get<bool>()) << a["source_frame"];
  }
  expect_matches_infer(arrays, bundled, 2, scenes, "r.png", "d.tiff");
}

TEST_F(EdgeProcess, RestartedSubscriberLosesOnlyTheFramesInBetween) {
  add_frames(3);
  auto reference = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  auto first = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 2)) << reference->err() << first->err();
  auto edge = start("grconv-edge",
                    {"--source", "replay:" + frames, "--model", model, "--rate", "10", "--frames", "80"});
  ASSERT_TRUE(eventually([&] { return line_count(*first) >= 4; }, 120s)) << edge->err();
  first->signal(SIGKILL);
  first->wait(5s);
  // The frames the reference receives now are lost to the killed subscriber: they are "in between".
  const size_t at_kill = line_count(*reference);
  ASSERT_TRUE(eventually([&] { return line_count(*reference) >= at_kill + 3; }, 60s)) << edge->err();
  auto second = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err();
  // Both subscribers have printed the last array.
  auto last_frame = [](const Process& p) {
    const auto arrays = json_lines(p.out());
    return arrays.empty() ? uint64_t(0) : arrays.back()["frame_number"].get<uint64_t>() + 1;
  };
  const uint64_t published = final_counts(*edge).published;
  EXPECT_TRUE(eventually(
      [&] { return line_count(*reference) >= published && last_frame(*second) == last_frame(*reference); }, 30s))
      << reference->out() << second->out();
  second->signal(SIGTERM);
  reference->signal(SIGTERM);
  ASSERT_EQ(second->wait(10s), 0);
  ASSERT_EQ(reference->wait(10s), 0);

  auto frames_of = [](const Process& p) {
    std::vector<uint64_t> v;
    for (const json& a : json_lines(p.out())) v.push_back(a["frame_number"]);
    return v;
  };
  const auto all = frames_of(*reference), before = frames_of(*first), after = frames_of(*second);
  ASSERT_GE(all.size(), 8u);
  ASSERT_TRUE(std::is_sorted(all.begin(), all.end()));
  EXPECT_EQ(all.size(), final_counts(*edge).published) << "the reference subscriber saw every array";
  ASSERT_GE(before.size(), 4u);
  ASSERT_GE(after.size(), 2u);
  // Each subscriber run saw an unbroken stretch of what was published; the first started before the
  // publisher, so its stretch starts with the very first array, and the restarted one runs to the last.
  auto stretch_of = [&](const std::vector<uint64_t>& seen) {
    auto it = std::find(all.begin(), all.end(), seen.front());
    EXPECT_NE(it, all.end());
    const size_t begin = size_t(it - all.begin());
    for (size_t i = 0; i < seen.size(); ++i) {
      EXPECT_LT(begin + i, all.size());
      if (begin + i < all.size()) {
        EXPECT_EQ(seen[i], all[begin + i]) << "lost or reordered within a subscription";
      }
    }
    return begin;
  };
  EXPECT_EQ(stretch_of(before), 0u);
  const size_t after_begin = stretch_of(after);
  EXPECT_EQ(after_begin + after.size(), all.size()) << "the restarted subscriber got every array to the end";
  EXPECT_GT(after.front(), before.back()) << "frames published while it was gone are the only ones missing";
}

TEST_P(EdgeProcessOnModel, CorruptFramesAreSkippedAndCountedInStatus) {
  add_frames(1, 200);  // frame10_
  std::ofstream(frames + "/frame11_r.png") << "not an image";
  {
    cv::Mat rgb, depth;
    make_scene(7, rgb, depth);
    cv::imwrite(frames + "/frame11_d.tiff", depth);
    write_frame(frames, "frame12_", rgb, cv::Mat(480, 640, CV_32FC1, cv::Scalar(NAN)));
    cv::Mat small_rgb, small_depth;
    cv::resize(rgb, small_rgb, cv::Size(400, 300));
    cv::resize(depth, small_depth, cv::Size(400, 300));
    write_frame(frames, "frame13_", small_rgb, small_depth);
    write_frame(frames, "frame14_", rgb, depth);
  }
  auto grasps = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  auto status = start("grconv-echo", {"rt/grconv/status", "--timeout", "300"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1) &&
              wait_for_subscribers<msg::EdgeStatus>("rt/grconv/status", 1))
      << grasps->err() << status->err();
  auto edge = start("grconv-edge", {"--source", "replay:" + frames, "--model", model, "--rate", "5", "--once",
                                    "--status-period", "0.25"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err();
  ASSERT_TRUE(eventually([&] { return status->out().find("\"finished\"") != std::string::npos; }, 10s))
      << status->out();
  grasps->signal(SIGTERM);
  status->signal(SIGTERM);
  grasps->wait(10s);
  status->wait(10s);

  std::vector<uint64_t> got;
  for (const json& a : json_lines(grasps->out())) got.push_back(a["frame_number"]);
  const auto statuses = json_lines(status->out());
  ASSERT_FALSE(statuses.empty());
  const json& last = statuses.back();
  EXPECT_EQ(last["state"], "finished");
  EXPECT_EQ(last["frames_corrupt"], 3);
  EXPECT_EQ(last["frames_captured"], 2);
  EXPECT_EQ(last["frames_published"].get<uint64_t>() + last["frames_dropped"].get<uint64_t>(), 2u);
  EXPECT_EQ(got.size(), last["frames_published"].get<uint64_t>());
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back(), 4u) << "frames 1-3 were corrupt and left a gap";
  if (got.size() == 2) {
    EXPECT_EQ(got.front(), 0u);
  }
  EXPECT_EQ(last["model_hash"], model_file_hash(model));
  EXPECT_FALSE(last["isa"].get<std::string>().empty());
  const std::string log = edge->err();
  EXPECT_NE(log.find("frame11_r.png"), std::string::npos) << log;
  EXPECT_NE(log.find("no valid pixel"), std::string::npos) << log;
  EXPECT_NE(log.find("size 400x300, expected 640x480"), std::string::npos) << log;
}

TEST_F(EdgeProcess, SigtermStopsTheNodeCleanly) {
  add_frames(2);
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "2", "--timeout", "120"});
  auto edge = start("grconv-edge", {"--source", "replay:" + frames, "--model", model, "--rate", "5", "--loop"});
  ASSERT_EQ(echo->wait(120s), 0) << edge->err();
  edge->signal(SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(edge->wait(20s), 0) << edge->err();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
  EXPECT_NE(edge->err().find("stopping"), std::string::npos) << edge->err();
}

TEST_F(EdgeProcess, OptionsFromAConfigFile) {
  add_frames(2);
  const std::string config = dir / "edge.toml";
  std::ofstream(config) << "# grconv-edge configuration\nsource = \"replay:" << frames << "\"\nmodel = \"" << model
                        << "\"\nrate = 4\nframes = 3\ngrasps = 2\nstatus-period = 0.5\n";
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
  auto edge = start("grconv-edge", {"--config", config, "--grasps", "1"});  // the command line wins
  ASSERT_EQ(edge->wait(120s), 0) << edge->err();
  const Counts c = final_counts(*edge);
  EXPECT_EQ(c.captured, 3u) << "frames = 3 from the file; the two-frame folder loops";
  EXPECT_TRUE(eventually([&] { return line_count(*echo) >= c.published; }, 30s)) << echo->out();
  echo->signal(SIGTERM);
  ASSERT_EQ(echo->wait(20s), 0) << echo->err();
  const auto arrays = json_lines(echo->out());
  ASSERT_EQ(arrays.size(), c.published);
  ASSERT_FALSE(arrays.empty());
  EXPECT_EQ(arrays.back()["source_frame"], "frame10_") << "frame 2 is the folder's first again";
  for (const json& a : arrays) EXPECT_LE(a["grasps"].size(), 1u);
}

TEST_F(EdgeProcess, ShippedExampleConfigIsValid) {
  add_frames(1);
  const std::string example = std::string(GRCONV_SOURCE_DIR) + "/firmware-host/grconv-edge/grconv-edge.example.toml";
  std::string out;
  EXPECT_EQ(run_program({program("grconv-edge"), "--config", example, "--source", "replay:" + frames, "--model", model,
                         "--frames", "1", "--once"},
                        dir.str(), &out),
            0)
      << out;
  EXPECT_NE(out.find("1 frames captured"), std::string::npos) << out;
}

TEST_F(EdgeProcess, ErrorsAreOneLineAndNonZero) {
  std::string out;
  EXPECT_EQ(run_program({program("grconv-edge"), "--source", "replay:" + (dir / "missing"), "--model", model},
                        dir.str(), &out),
            1);
  EXPECT_NE(out.find("grconv-edge: error: replay folder"), std::string::npos) << out;
  EXPECT_EQ(run_program({program("grconv-edge"), "--source", "replay:" + frames, "--model", dir / "no.grcv"}, dir.str(),
                        &out),
            1);
  EXPECT_EQ(run_program({program("grconv-edge"), "--help"}, dir.str(), &out), 0);
  EXPECT_NE(out.find("--source"), std::string::npos);
  EXPECT_EQ(run_program({program("grconv-echo"), "rt/grconv/nope"}, dir.str(), &out), 1);
  EXPECT_NE(out.find("unknown topic"), std::string::npos) << out;
  EXPECT_EQ(
      run_program({program("grconv-echo"), "/grconv/status", "--count", "1", "--timeout", "0.3"}, dir.str(), &out), 2);
  EXPECT_NE(out.find("timed out"), std::string::npos) << out;
}

}  // namespace
}  // namespace grconv::testing
