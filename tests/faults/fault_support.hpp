#pragma once
// Helpers for the fault-injection tests: the programs as child processes (edge/edge_test_support.hpp), a
// grasp feed published from this process, a recorder of the commands and joint states on the bus, and the
// controller configuration that makes homing a real motion (the simulator starts at the default home).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "calib/kinematics/baxter.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/dds/writer_lock.hpp"
#include "edge/edge_test_support.hpp"

namespace grconv::testing {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Grasp arrays with fresh stamps at a fixed rate (empty arrays keep the controller's grasp input fresh without
// giving it anything to pick), until stopped.
class GraspFeed {
 public:
  GraspFeed(const dds::Participant& participant, double rate_hz)
      : writer_(participant, topics::kGrasps, topics::kGraspsQos), thread_([this, rate_hz] { run(rate_hz); }) {}
  ~GraspFeed() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  uint64_t published() const { return published_; }
  // The newest array written (a copy), for tests that replay it.
  msg::GraspArray last() {
    std::lock_guard lock(mutex_);
    return last_;
  }
  // Writes `a` on the feed's own writer (a replay from the same source).
  void replay(const msg::GraspArray& a) {
    std::lock_guard lock(mutex_);
    writer_.write(a);
  }

 private:
  void run(double rate_hz) {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    auto next = Clock::now();
    msg::GraspArray a;
    a.camera_id = "feed";
    a.image_width = 640;
    a.image_height = 480;
    while (!stop_) {
      a.header.stamp = msg::Time::from_ns(dds::wall_time_ns());
      ++a.frame_number;
      {
        std::lock_guard lock(mutex_);
        writer_.write(a);
        last_ = a;
      }
      ++published_;
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  dds::Writer<msg::GraspArray> writer_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> published_{0};
  std::mutex mutex_;
  msg::GraspArray last_;
  std::thread thread_;
};

// Every left-arm JointCommand seen on the bus, and every JointState of the robot (one writer, as the controller
// holds one: the simulator, or the next one once it is gone; a test's stray writer is not the arm), with the time
// it arrived.
class BusRecorder {
 public:
  struct Sample {
    double t;
    kin::JointVector q;
  };
  explicit BusRecorder(const dds::Participant& participant)
      : commands_(participant, topics::kLeftJointCommand, topics::kCommandQos),
        states_(participant, topics::kJointStates, topics::kStateQos),
        robot_(states_.entity()),
        t0_(Clock::now()),
        thread_([this] { run(); }) {}
  ~BusRecorder() {
    stop_ = true;
    thread_.join();
  }
  double now() const { return seconds_since(t0_); }
  std::vector<Sample> commands() {
    std::lock_guard lock(mutex_);
    return commands_log_;
  }
  std::vector<Sample> states() {
    std::lock_guard lock(mutex_);
    return states_log_;
  }
  std::vector<Sample> commands_between(double a, double b) {
    std::vector<Sample> out;
    for (const Sample& s : commands())
      if (s.t >= a && s.t < b) out.push_back(s);
    return out;
  }
  // The newest measured position of the left arm.
  kin::JointVector measured() {
    std::lock_guard lock(mutex_);
    return states_log_.empty() ? kin::JointVector::Zero() : states_log_.back().q;
  }
  msg::JointState last_state() {
    std::lock_guard lock(mutex_);
    return last_state_;
  }

 private:
  void run() {
    msg::JointCommand c;
    msg::JointState s;
    dds::SampleInfo info;
    while (!stop_) {
      bool any = false;
      while (commands_.try_take(c)) {
        any = true;
        if (c.command.size() < 7) continue;
        Sample x{now(), {}};
        for (int i = 0; i < 7; ++i) x.q[i] = c.command[size_t(i)];
        std::lock_guard lock(mutex_);
        commands_log_.push_back(x);
      }
      while (states_.try_take(s, &info)) {
        any = true;
        if (robot_.admit(info.publication_handle) == dds::WriterLock::Verdict::other) continue;  // a stray writer
        if (!order_.take(s.header.stamp.to_ns())) continue;  // a test's replayed old state, not the arm
        Sample x{now(), {}};
        bool found = true;
        for (int i = 0; i < 7; ++i) {
          const std::string want = std::string("left_") + kShort[i];
          size_t k = 0;
          while (k < s.name.size() && s.name[k] != want) ++k;
          if (k >= s.position.size()) {
            found = false;
            break;
          }
          x.q[i] = s.position[k];
        }
        if (!found) continue;
        std::lock_guard lock(mutex_);
        states_log_.push_back(x);
        last_state_ = s;
      }
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  static constexpr const char* kShort[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  dds::Reader<msg::JointCommand> commands_;
  dds::Reader<msg::JointState> states_;
  dds::WriterLock robot_;
  Clock::time_point t0_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<Sample> commands_log_, states_log_;
  dds::NewerOnly order_;
  msg::JointState last_state_;
  std::thread thread_;
};

// A home pose away from the simulator's start (Baxter's neutral pose), reached slowly: homing becomes a motion
// of a few seconds that a fault can interrupt.
inline kin::JointVector far_home() {
  kin::JointVector q = kin::baxter_neutral();
  q[0] += 0.5;
  q[3] += 0.4;
  q[5] -= 0.4;
  return q;
}
inline std::string far_home_config(double speed_scale = 0.15) {
  const kin::JointVector h = far_home();
  std::string home;
  for (int i = 0; i < 7; ++i) home += (i ? ", " : "") + std::to_string(h[i]);
  return R"({"home_rad": [)" + home + R"(], "speed_scale": )" + std::to_string(speed_scale) + "}";
}

// Largest per-joint difference.
inline double max_abs_diff(const kin::JointVector& a, const kin::JointVector& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// The duration in the controller's "<stage>: N waypoints, D s" log line, once it appears (0 on timeout).
inline double wait_for_motion(const Process& p, const std::string& stage, std::chrono::milliseconds timeout,
                              size_t after = 0) {
  const std::regex re(stage + R"(: \d+ waypoints, ([0-9.]+) s)");
  double d = 0;
  eventually(
      [&] {
        const std::string err = p.err();
        std::smatch m;
        const std::string tail = err.size() > after ? err.substr(after) : std::string();
        if (std::regex_search(tail, m, re)) d = std::stod(m[1]);
        return d > 0;
      },
      timeout);
  return d;
}

inline bool log_has(const Process& p, const std::string& text, size_t after = 0) {
  const std::string err = p.err();
  return err.size() > after && err.find(text, after) != std::string::npos;
}

}  // namespace grconv::testing
