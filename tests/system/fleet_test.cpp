// A cell on one loopback DDS domain, as real processes: three edge nodes (cameras camA, camB, camC, each its own
// scene, each under its own ROS 2 namespace), two simulated arms (armA, armB) and two controllers, A following
// camA and driving armA, B following camB and driving armB; camC has no arm. What must hold:
//   - each arm picks where its own camera's grasp is and nowhere near another camera's grasps;
//   - each controller plans only from its camera's arrays, and its second plan from a newer array than its
//     first (the newest, never a stale one);
//   - camC killed and restarted mid-run changes nothing for the others (A's and B's frames keep counting up,
//     both picks complete);
//   - nothing appears on the topics without a namespace.
// No timing asserts: every wait is generous, so a loaded machine only makes it slower.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <thread>

#include "calib/task/pick_place.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"
#include "edge/edge_test_support.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

constexpr const char* kCameras[] = {"camA", "camB", "camC"};

// Every array of the three cameras (this process's own readers), and anything on the un-namespaced topics.
class CellRecorder {
 public:
  struct Array {
    uint64_t frame_number;
    std::string camera_id, source_frame;
    std::vector<Eigen::Vector3d> points;  // camera frame, one per grasp (NaN when no depth)
  };

  explicit CellRecorder(const dds::Participant& p)
      : stray_grasps_(p, topics::kGrasps, topics::kGraspsQos),
        stray_commands_(p, topics::kLeftJointCommand, topics::kCommandQos),
        stray_states_(p, topics::kJointStates, topics::kStateQos) {
    for (const char* cam : kCameras)
      readers_.push_back(std::make_unique<dds::Reader<msg::GraspArray>>(p, topics::in_namespace(cam, topics::kGrasps),
                                                                        topics::kGraspsQos));
    thread_ = std::thread([this] { run(); });
  }
  ~CellRecorder() {
    stop_ = true;
    thread_.join();
  }
  std::vector<Array> arrays(size_t camera) {
    std::lock_guard lock(mutex_);
    return arrays_[camera];
  }
  uint64_t stray() const { return stray_; }

 private:
  void run() {
    msg::GraspArray a;
    msg::JointCommand c;
    msg::JointState s;
    while (!stop_) {
      bool any = false;
      for (size_t k = 0; k < readers_.size(); ++k)
        while (readers_[k]->try_take(a)) {
          any = true;
          Array r{a.frame_number, a.camera_id, a.source_frame, {}};
          for (const msg::Grasp& g : a.grasps) r.points.emplace_back(g.x, g.y, g.z);
          std::lock_guard lock(mutex_);
          arrays_[k].push_back(std::move(r));
        }
      while (stray_grasps_.try_take(a)) ++stray_, any = true;
      while (stray_commands_.try_take(c)) ++stray_, any = true;
      while (stray_states_.try_take(s)) ++stray_, any = true;
      if (!any) std::this_thread::sleep_for(2ms);
    }
  }
  std::vector<std::unique_ptr<dds::Reader<msg::GraspArray>>> readers_;
  dds::Reader<msg::GraspArray> stray_grasps_;
  dds::Reader<msg::JointCommand> stray_commands_;
  dds::Reader<msg::JointState> stray_states_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> stray_{0};
  std::mutex mutex_;
  std::map<size_t, std::vector<Array>> arrays_;
  std::thread thread_;
};

// Where the controller puts the tool for a grasp at camera point p (calib/task/pick_place: the grasp depth below
// the surface, never into the table).
Eigen::Vector3d grasp_position(const task::PickPlaceConfig& c, const Eigen::Vector3d& p_camera) {
  Eigen::Vector3d p = c.base_T_camera * p_camera;
  p.z() = std::max(p.z() - c.grasp_depth_m, c.table_z_m + c.table_clearance_m);
  return p;
}

// The "planned from camera 'X' frame N" lines of a controller's log, in order.
std::vector<std::pair<std::string, uint64_t>> plans(const std::string& log) {
  static const std::regex re(R"(planned from camera '([^']*)' frame (\d+))");
  std::vector<std::pair<std::string, uint64_t>> out;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator(); ++it)
    out.emplace_back((*it)[1], std::stoull((*it)[2]));
  return out;
}

// The left tool position each time the simulated arm's gripper was told to close (sim --record lines).
std::vector<Eigen::Vector3d> close_positions(const std::string& record, double closed) {
  std::vector<Eigen::Vector3d> out;
  double previous = -1;
  for (const json& line : json_lines(ChildProcess::slurp(record))) {
    const json& left = line["left"];
    const double target = left["gripper_target"].get<double>();
    if (target == closed && previous != closed) {
      const json& tcp = left["tcp"];
      out.emplace_back(tcp[0].get<double>(), tcp[1].get<double>(), tcp[2].get<double>());
    }
    previous = target;
  }
  return out;
}

// Camera k's frame folder: one synthetic tabletop scene (grconv synth's generator) from `seed`, replayed in a
// loop by its edge node, and with `camera_json` the generator's camera.json beside it.
void write_camera_scene(const std::filesystem::path& dir, size_t k, uint32_t seed, bool camera_json) {
  const std::string frames = (dir / kCameras[k]).string();
  std::filesystem::create_directories(frames);
  const synth::SceneGenerator generator(seed);
  RgbdFrame frame;
  generator.render(0, frame);
  write_frame(frames, std::string(kCameras[k]) + "_scene_", frame.rgb, frame.depth);
  if (camera_json) synth::write_scene_camera(frames + "/camera.json", generator.config().camera);
}

json summary_of(const ChildProcess& p) {
  const std::string out = p.out();
  const auto nl = out.find_last_of('\n', out.size() >= 2 ? out.size() - 2 : 0);
  return json::parse(out.substr(nl == std::string::npos ? 0 : nl + 1), nullptr, false);
}

TEST(Fleet, ThreeCamerasTwoArmsEachArmActsOnlyOnItsOwnCamerasNewestGrasps) {
  dds_env();
  for (const char* p : {"grconv-edge", "grconv-controller", "grconv-sim-baxter"})
    ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
  TempDir dir;
  // One synthetic tabletop scene per camera (grconv synth's generator, with its camera.json), replayed in a loop:
  // the same grasps every frame, different from the other cameras'.
  const uint32_t seeds[] = {11, 23, 37};
  for (size_t k = 0; k < 3; ++k) write_camera_scene(dir.str(), k, seeds[k], /*camera_json=*/true);
  const task::PickPlaceConfig config;  // the controllers run on their defaults

  const dds::Participant participant;
  CellRecorder cell(participant);
  int n = 0;
  auto start = [&](const std::string& name, std::vector<std::string> args) {
    args.insert(args.begin(), program(name));
    const std::string base = dir / (name + "-" + std::to_string(n++));
    return std::make_unique<ChildProcess>(args, base + ".out", base + ".err");
  };
  auto start_edge = [&](size_t k) {
    return start("grconv-edge", {"--source", "replay:" + (dir / kCameras[k]), "--loop", "--rate", "4", "--threads", "1",
                                 "--grasps", "3", "--namespace", kCameras[k], "--camera-id", kCameras[k]});
  };
  const std::string record[2] = {dir / "armA.jsonl", dir / "armB.jsonl"};
  auto sim_a = start("grconv-sim-baxter", {"--namespace", "armA", "--record", record[0]});
  auto sim_b = start("grconv-sim-baxter", {"--namespace", "armB", "--record", record[1]});
  std::unique_ptr<ChildProcess> edges[3] = {start_edge(0), start_edge(1), start_edge(2)};
  // A generous watchdog: three edge nodes on a loaded machine may publish late; holding is not what this tests.
  const std::vector<std::string> common = {"--cycles", "2", "--timeout", "150", "--grasp-timeout", "10"};
  auto controller_args = [&](const char* camera, const char* arm) {
    std::vector<std::string> a = {"--camera", camera, "--camera-id", camera, "--robot-namespace", arm};
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };
  std::unique_ptr<ChildProcess> controllers[2] = {start("grconv-controller", controller_args("camA", "armA")),
                                                  start("grconv-controller", controller_args("camB", "armB"))};

  // camC dies and comes back while both arms are mid-task (after their first plan).
  ASSERT_TRUE(
      eventually([&] { return !plans(controllers[0]->err()).empty() && !plans(controllers[1]->err()).empty(); }, 120s))
      << controllers[0]->err() << controllers[1]->err() << edges[0]->err() << edges[1]->err();
  ASSERT_TRUE(eventually([&] { return cell.arrays(2).size() >= 2; }, 60s)) << edges[2]->err();
  edges[2]->signal(SIGKILL);
  ASSERT_EQ(edges[2]->wait(10s), 128 + SIGKILL);
  const size_t c_before = cell.arrays(2).size();
  edges[2] = start_edge(2);
  ASSERT_TRUE(eventually(
      [&] {
        const auto c = cell.arrays(2);
        return c.size() > c_before && c.back().frame_number < c[c_before - 1].frame_number;
      },
      60s))
      << "the restarted camC (frames counted from 0 again) never arrived\n"
      << edges[2]->err();

  int codes[2];
  for (size_t k = 0; k < 2; ++k) codes[k] = controllers[k]->wait(160s);
  for (auto& e : edges) e->signal(SIGTERM);
  sim_a->signal(SIGTERM);
  sim_b->signal(SIGTERM);
  for (auto& e : edges) EXPECT_EQ(e->wait(20s), 0) << e->err();
  ASSERT_EQ(sim_a->wait(20s), 0) << sim_a->err();
  ASSERT_EQ(sim_b->wait(20s), 0) << sim_b->err();

  std::vector<CellRecorder::Array> arrays[3];
  for (size_t k = 0; k < 3; ++k) {
    arrays[k] = cell.arrays(k);
    ASSERT_FALSE(arrays[k].empty()) << kCameras[k] << " published nothing";
    for (const auto& a : arrays[k]) {
      ASSERT_EQ(a.camera_id, kCameras[k]) << "an array of another camera on " << kCameras[k] << "'s topic";
      ASSERT_EQ(a.source_frame, std::string(kCameras[k]) + "_scene_") << "another camera's scene";
    }
  }
  // camA and camB never restarted: their frame numbers only grew, through camC's restart.
  for (size_t k = 0; k < 2; ++k)
    for (size_t i = 1; i < arrays[k].size(); ++i)
      ASSERT_GT(arrays[k][i].frame_number, arrays[k][i - 1].frame_number) << kCameras[k] << " array " << i;
  EXPECT_EQ(cell.stray(), 0u) << "samples on the topics without a namespace";

  for (size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(std::string("controller ") + kCameras[k]);
    const ChildProcess& c = *controllers[k];
    ASSERT_EQ(codes[k], 0) << c.err();
    const json s = summary_of(c);
    ASSERT_TRUE(s.is_object()) << c.out();
    ASSERT_EQ(s["result"], "done") << c.err();
    EXPECT_EQ(s["cycles"], 2);
    EXPECT_EQ(s["grasps_topic"], topics::in_namespace(kCameras[k], topics::kGrasps));
    EXPECT_EQ(s["grasp_arrays_ignored"], 0) << "an older or duplicate array reached the controller";
    EXPECT_EQ(s["camera_id"], kCameras[k]);
    EXPECT_FALSE(s["mixed_grasp_topic"].get<bool>()) << "another camera's arrays on " << kCameras[k] << "'s topic";
    // Every plan from its own camera; the second from a newer array than the first.
    const auto p = plans(c.err());
    ASSERT_EQ(p.size(), 2u) << c.err();
    for (const auto& [camera, frame] : p) EXPECT_EQ(camera, kCameras[k]) << c.err();
    EXPECT_GT(p[1].second, p[0].second) << "the second pick must use a newer array";
    ASSERT_EQ(s["grasp_camera_id"], kCameras[k]);
    ASSERT_EQ(s["grasp_frame_number"].get<uint64_t>(), p[1].second);

    // The plan is the grasp of that very array of its camera...
    const uint64_t frame = p[1].second;
    const int index = s["grasp_index"].get<int>();
    auto it = std::find_if(arrays[k].begin(), arrays[k].end(), [&](const auto& a) { return a.frame_number == frame; });
    ASSERT_NE(it, arrays[k].end()) << "frame " << frame << " of " << kCameras[k] << " was never published";
    ASSERT_LT(index, int(it->points.size()));
    const Eigen::Vector3d want = grasp_position(config, it->points[size_t(index)]);
    const json& pos = s["grasp_pose_base"]["position_m"];
    const Eigen::Vector3d planned(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
    EXPECT_LT((planned - want).norm(), 1e-3) << "the plan is not the grasp of " << kCameras[k] << " frame " << frame;

    // ... and the arm closed its gripper there (both picks: every array of a camera carries the same grasps),
    // far from every grasp the other cameras published.
    const auto closes = close_positions(record[k], config.gripper_closed);
    ASSERT_EQ(closes.size(), 2u) << "arm " << k << " closed its gripper " << closes.size() << " times";
    for (const Eigen::Vector3d& tool : closes) {
      double own = 1e9, other = 1e9;
      for (size_t cam = 0; cam < 3; ++cam)
        for (const auto& a : arrays[cam])
          for (const Eigen::Vector3d& q : a.points) {
            if (!q.allFinite()) continue;
            const double d = (grasp_position(config, q) - tool).norm();
            (cam == k ? own : other) = std::min(cam == k ? own : other, d);
          }
      std::printf("[ fleet ] arm %c closed %.1f mm from its camera's nearest grasp, %.1f mm from any other camera's\n",
                  "AB"[k], own * 1e3, other * 1e3);
      EXPECT_LT(own, 0.005);
      EXPECT_GT(other, 0.02) << "another camera's grasp is as close: the scenes do not tell the cameras apart";
    }
  }
}

// Two edge nodes started without a namespace (a second camera whose launch forgot it): camA and camB interleave
// on rt/grconv/grasps. The controller calibrated for camA plans only from camA's arrays, counts camB's and
// reports the topic mixed; the arm closes at camA's grasp, far from camB's.
TEST(Fleet, TwoEdgeNodesOnOneTopicOnlyTheCalibratedCamerasGraspsArePlannedFrom) {
  dds_env();
  for (const char* p : {"grconv-edge", "grconv-controller", "grconv-sim-baxter"})
    ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
  TempDir dir;
  const uint32_t seeds[] = {11, 23};
  for (size_t k = 0; k < 2; ++k) write_camera_scene(dir.str(), k, seeds[k], /*camera_json=*/false);
  const task::PickPlaceConfig config;

  const dds::Participant participant;
  // Deeper than the topic's keep-last 1: two writers share the topic's one instance, and the recorder keeps every
  // array of both between its takes.
  dds::QosSpec record_qos = topics::kGraspsQos;
  record_qos.depth = 256;
  dds::Reader<msg::GraspArray> topic(participant, topics::kGrasps, record_qos);
  std::map<std::string, std::vector<CellRecorder::Array>> arrays;  // by camera id, as published
  auto record = [&] {
    msg::GraspArray a;
    while (topic.try_take(a)) {
      CellRecorder::Array r{a.frame_number, a.camera_id, a.source_frame, {}};
      for (const msg::Grasp& g : a.grasps) r.points.emplace_back(g.x, g.y, g.z);
      arrays[a.camera_id].push_back(std::move(r));
    }
  };
  int n = 0;
  auto start = [&](const std::string& name, std::vector<std::string> args) {
    args.insert(args.begin(), program(name));
    const std::string base = dir / (name + "-" + std::to_string(n++));
    return std::make_unique<ChildProcess>(args, base + ".out", base + ".err");
  };
  const std::string sim_record = dir / "arm.jsonl";
  auto sim = start("grconv-sim-baxter", {"--record", sim_record});
  std::unique_ptr<ChildProcess> edges[2];
  for (size_t k = 0; k < 2; ++k)
    edges[k] = start("grconv-edge", {"--source", "replay:" + (dir / kCameras[k]), "--loop", "--rate", "4", "--threads",
                                     "1", "--grasps", "3", "--camera-id", kCameras[k]});
  // The recorder takes both cameras' arrays before the controller starts, so that every array the controller can
  // plan from was recorded too (both readers are reliable; the recorder's was matched first).
  ASSERT_TRUE(eventually(
      [&] {
        record();
        return !arrays["camA"].empty() && !arrays["camB"].empty();
      },
      60s))
      << edges[0]->err() << edges[1]->err();
  auto controller = start("grconv-controller",
                          {"--camera-id", "camA", "--cycles", "1", "--timeout", "150", "--grasp-timeout", "10"});
  ASSERT_TRUE(eventually(
      [&] {
        record();
        return !controller->running();
      },
      160s))
      << controller->err();
  const int code = controller->wait(10s);
  record();
  for (auto& e : edges) e->signal(SIGTERM);
  sim->signal(SIGTERM);
  for (auto& e : edges) EXPECT_EQ(e->wait(20s), 0) << e->err();
  ASSERT_EQ(sim->wait(20s), 0) << sim->err();
  ASSERT_EQ(code, 0) << controller->err();
  ASSERT_FALSE(arrays["camA"].empty()) << edges[0]->err();
  ASSERT_FALSE(arrays["camB"].empty()) << "camB never shared the topic: nothing was mixed\n" << edges[1]->err();

  const json s = summary_of(*controller);
  ASSERT_TRUE(s.is_object()) << controller->out();
  ASSERT_EQ(s["result"], "done") << controller->err();
  EXPECT_EQ(s["camera_id"], "camA");
  EXPECT_EQ(s["grasp_camera_id"], "camA");
  EXPECT_TRUE(s["mixed_grasp_topic"].get<bool>());
  EXPECT_GT(s["other_cameras"]["camB"].get<uint64_t>(), 0u);
  for (const auto& [camera, frame] : plans(controller->err())) EXPECT_EQ(camera, "camA") << controller->err();
  EXPECT_NE(controller->err().find("camB"), std::string::npos) << "the other camera is not named";

  // The plan is the grasp of camA's array it names, and the arm closed there, far from every grasp of camB.
  const uint64_t frame = s["grasp_frame_number"].get<uint64_t>();
  const auto& own = arrays["camA"];
  auto it = std::find_if(own.begin(), own.end(), [&](const auto& a) { return a.frame_number == frame; });
  ASSERT_NE(it, own.end()) << "camA's frame " << frame << " was never published";
  const int index = s["grasp_index"].get<int>();
  ASSERT_LT(index, int(it->points.size()));
  const json& pos = s["grasp_pose_base"]["position_m"];
  const Eigen::Vector3d planned(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
  EXPECT_LT((planned - grasp_position(config, it->points[size_t(index)])).norm(), 1e-3);
  const auto closes = close_positions(sim_record, config.gripper_closed);
  ASSERT_EQ(closes.size(), 1u);
  double to_b = 1e9;
  for (const auto& a : arrays["camB"])
    for (const Eigen::Vector3d& q : a.points)
      if (q.allFinite()) to_b = std::min(to_b, (grasp_position(config, q) - closes[0]).norm());
  std::printf("[ fleet ] one topic, two cameras: closed %.1f mm from the plan, %.1f mm from camB's nearest grasp\n",
              (closes[0] - planned).norm() * 1e3, to_b * 1e3);
  EXPECT_LT((closes[0] - planned).norm(), 0.005);
  EXPECT_GT(to_b, 0.02) << "camB's grasps are as close: the scenes do not tell the cameras apart";
}

}  // namespace
}  // namespace grconv::testing
