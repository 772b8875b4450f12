// The CiA 402 master against simulated drives running in their own process (grconv-can-drive-sim) over a
// socketpair(AF_UNIX, SOCK_SEQPACKET) carrying Linux can_frames: real sockets, real processes, real time.
#include <gtest/gtest.h>

#include <pthread.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include "can_test_support.hpp"
#include "common/eventually.hpp"
#include "drivers/can/bus_config.hpp"
#include "drivers/can/cia402_master.hpp"
#include "drivers/can/emcy.hpp"

namespace grconv::can {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct TrajectoryRun;
class SyncStallingTransport;

class MasterWithSimulatedDrives : public ::testing::Test {
 protected:
  void start(std::vector<std::string> sim_args = {}) {
    config_ = load_bus_config(testing::bundled_config());
    sim_ = std::make_unique<DriveSimProcess>(
        DriveSimProcess::Options{testing::drive_sim_program(), testing::bundled_config(), std::move(sim_args)});
    master_ = std::make_unique<Cia402Master>(sim_->bus(), config_);
  }
  void bring_up() {
    start();
    master_->configure();
    master_->activate();
  }
  // Like start(), with the master on a SyncStallingTransport over the simulator's bus.
  void start_stalling(unsigned every, std::chrono::milliseconds stall) {
    config_ = load_bus_config(testing::bundled_config());
    sim_ = std::make_unique<DriveSimProcess>(
        DriveSimProcess::Options{testing::drive_sim_program(), testing::bundled_config(), {}});
    stalling_ = std::make_unique<SyncStallingTransport>(sim_->bus(), every, stall);
    master_ = std::make_unique<Cia402Master>(*stalling_, config_);
  }
  TrajectoryRun run_trajectory(int cycles);
  std::string timing_not_measurable();
  void TearDown() override {
    if (HasFailure() && master_) {
      for (const auto& e : master_->drain_events()) std::printf("  event: %s\n", e.c_str());
    }
    master_.reset();
    if (sim_) {
      EXPECT_EQ(sim_->stop(), 0) << "the simulator exits cleanly";
    }
  }
  // Waits until `pred(snapshot)` or the timeout; returns the last snapshot.
  template <typename Pred>
  MasterSnapshot wait_for(Pred pred, std::chrono::milliseconds timeout) {
    MasterSnapshot s;
    const auto deadline = Clock::now() + timeout;
    do {
      master_->snapshot(s);
      if (pred(s)) return s;
      std::this_thread::sleep_for(2ms);
    } while (Clock::now() < deadline);
    return s;
  }
  nlohmann::json sim_stats() { return testing::sim_query(*sim_, "stats"); }

  BusConfig config_;
  std::unique_ptr<DriveSimProcess> sim_;
  std::unique_ptr<SyncStallingTransport> stalling_;
  std::unique_ptr<Cia402Master> master_;  // after stalling_: destroyed first
};

TEST_F(MasterWithSimulatedDrives, BringsEightDrivesToOperationEnabledAndReachesCommandedPositions) {
  bring_up();
  MasterSnapshot s = master_->snapshot();
  ASSERT_EQ(s.mode, MasterMode::running);
  ASSERT_EQ(s.nodes.size(), 8u);
  for (const NodeStatus& n : s.nodes) {
    EXPECT_EQ(n.state, cia402::State::operation_enabled);
    EXPECT_EQ(n.nmt, canopen::NmtState::operational);
    EXPECT_TRUE(n.heartbeat_alive);
  }
  const nlohmann::json stats = sim_stats();
  for (const auto& n : stats["nodes"]) {
    EXPECT_EQ(n["state"], "operation enabled");
    EXPECT_EQ(n["heartbeat_ms"], 20) << "the master wrote 0x1017";
  }
  // A pose inside every joint's limits (the gripper half open), reached at each joint's speed limit.
  const std::vector<double> goal{0.5, -0.6, 1.2, 1.0, -0.8, 0.9, 2.0, 0.05};
  master_->set_targets(goal);
  s = wait_for(
      [&](const MasterSnapshot& m) {
        for (std::size_t i = 0; i < goal.size(); ++i)
          if (std::abs(m.nodes[i].position - goal[i]) > 1e-5) return false;
        return true;
      },
      3s);
  for (std::size_t i = 0; i < goal.size(); ++i)
    EXPECT_NEAR(s.nodes[i].position, goal[i], 1.0 / std::abs(config_.nodes[i].counts_per_unit))
        << config_.nodes[i].name;
  std::vector<double> read(8);
  EXPECT_TRUE(master_->read_positions(read));
  EXPECT_NEAR(read[6], 2.0, 1e-5);
  // The drive's own encoder (counts) agrees with the master's SI value.
  const nlohmann::json after = sim_stats();
  EXPECT_EQ(after["nodes"][6]["position"].get<int>(), config_.nodes[6].to_counts(2.0));
  EXPECT_EQ(s.stats.malformed_frames, 0u);
  EXPECT_EQ(s.stats.unknown_frames, 0u);
}

TEST_F(MasterWithSimulatedDrives, RefusesTargetsOutsideLimitsAndRateLimitsSteps) {
  bring_up();
  std::vector<double> goal(8, 0.0);
  goal[3] = 3.0;  // e1 max is 2.618
  try {
    master_->set_targets(goal);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::bad_argument);
    EXPECT_NE(std::string(e.what()).find("left_e1"), std::string::npos) << e.what();
  }
  goal[3] = 0.0;
  goal[0] = 1.5;  // 1.5 rad at 2 rad/s takes 0.75 s
  const auto set_at = Clock::now();
  master_->set_targets(goal);
  std::this_thread::sleep_for(200ms);  // part of the way
  const MasterSnapshot s = master_->snapshot();
  // Against the time that passed here (a loaded machine oversleeps), not the time asked for.
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - set_at).count();
  EXPECT_GT(s.nodes[0].position, 0.2);
  EXPECT_LT(s.nodes[0].position, elapsed_s * 2.0 * 1.3) << "no faster than max_velocity";
  EXPECT_EQ(s.mode, MasterMode::running) << "a big step is not a following error: the master ramps it";
}

// Measures how late high-priority threads, one pinned to each CPU, wake from 1 ms sleeps: a stall of the
// machine (the host not running one of this VM's CPUs, seen here at up to 100 ms every few tens of seconds)
// shows up as a long oversleep on that CPU. It tells a stall of the machine apart from a fault of the master.
// It can only judge when its threads got what the master's cycle thread gets (SCHED_FIFO, each on its CPU):
// at normal priority the scheduler favours threads that sleep 1 ms and run for microseconds, so they wake on
// time while a busier thread waits tens of ms; able() says whether that holds.
class StallMonitor {
 public:
  StallMonitor() {
    const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned cpu = 0; cpu < cpus; ++cpu) threads_.emplace_back([this, cpu] { watch(cpu); });
    while (started_ < cpus) std::this_thread::yield();
  }
  ~StallMonitor() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }
  long worst_us() const { return worst_us_; }
  bool able() const { return !refused_; }
  // Other threads of the measurement report their own oversleeps here (the test's controller loop).
  void report(long over_us) {
    long seen = worst_us_;
    while (over_us > seen && !worst_us_.compare_exchange_weak(seen, over_us)) {
    }
  }

 private:
  void watch(unsigned cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    sched_param sp{};
    sp.sched_priority = 60;
    if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0 ||
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0)
      refused_ = true;
    ++started_;
    while (!stop_) {
      const auto t = Clock::now();
      std::this_thread::sleep_for(1ms);
      report(static_cast<long>(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t - 1ms).count()));
    }
  }
  std::atomic<bool> stop_{false}, refused_{false};
  std::atomic<unsigned> started_{0};
  std::atomic<long> worst_us_{0};
  std::vector<std::thread> threads_;
};

// Runs the calling thread at a real-time priority between the simulator's (40) and the master's (50), as a
// controller's loop would run, and puts the old policy back at the end of the scope. `granted` says if it took.
class RealtimeScope {
 public:
  explicit RealtimeScope(int priority) {
    pthread_getschedparam(pthread_self(), &old_policy_, &old_param_);
    sched_param sp{};
    sp.sched_priority = priority;
    granted_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  ~RealtimeScope() { pthread_setschedparam(pthread_self(), old_policy_, &old_param_); }
  bool granted() const { return granted_; }

 private:
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
  bool granted_ = false;
};

struct TrajectoryRun {
  unsigned long cycles = 0;  // what the controller side asked for, one per 10 ms
  unsigned long syncs = 0, sim_syncs = 0, overruns = 0, counter_gaps = 0, missed_tpdo = 0, rpdo_shortfall = 0;
  double max_interval_us = 0, worst_tracking = 0, max_lateness_us = 0, mean_lateness_us = 0;
  long machine_stall_us = 0;
  std::string stop_reason;
  bool ok() const {
    return stop_reason.empty() && syncs + 5 >= cycles && syncs <= cycles + 5 && overruns == 0 && counter_gaps == 0 &&
           max_interval_us < 20000 && missed_tpdo == 0 && rpdo_shortfall == 0 && worst_tracking < 0.03 &&
           (sim_syncs + 3 >= syncs && sim_syncs <= syncs + 3);
  }
  // Whether a failed run is the master's doing: the machine (every CPU, and the controller loop) ran on time.
  bool master_at_fault() const { return !ok() && machine_stall_us < kMachineStallLimitUs; }
  static constexpr long kMachineStallLimitUs = 8000;
  void print(const char* what) const {
    std::printf(
        "  %s: %lu SYNCs in %lu cycles (drives saw %lu), master lateness max %.0f us mean %.0f us, overruns "
        "%lu; drives: max SYNC interval %.0f us, counter gaps %lu, missed TPDOs %lu; worst tracking %.4f rad; "
        "machine stall %ld us%s%s\n",
        what, syncs, cycles, sim_syncs, max_lateness_us, mean_lateness_us, overruns, max_interval_us, counter_gaps,
        missed_tpdo, worst_tracking, machine_stall_us, stop_reason.empty() ? "" : "; stopped: ", stop_reason.c_str());
  }
};

// A CanTransport that forwards everything to another and holds the sending thread for `stall` before every
// `every`-th SYNC: with it the master really misses SYNC deadlines, as a latency bug in its cycle would make it.
class SyncStallingTransport final : public CanTransport {
 public:
  SyncStallingTransport(CanTransport& inner, unsigned every, std::chrono::milliseconds stall)
      : inner_(inner), every_(every), stall_(stall) {}
  void arm(bool on) { armed_ = on; }
  unsigned long stalls() const { return stalls_; }

  void send(const ::can_frame& frame, std::chrono::milliseconds timeout) override {
    if (armed_ && frame.can_id == canopen::cob::sync && ++syncs_ % every_ == 0) {
      ++stalls_;
      std::this_thread::sleep_for(stall_);
    }
    inner_.send(frame, timeout);
  }
  bool receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info) override {
    return inner_.receive(frame, timeout, info);
  }
  void set_filters(std::span<const ::can_filter> filters) override { inner_.set_filters(filters); }
  int poll_fd() const override { return inner_.poll_fd(); }
  const std::string& name() const override { return inner_.name(); }
  const TransportStats& stats() const override { return inner_.stats(); }

 private:
  CanTransport& inner_;
  const unsigned every_;
  const std::chrono::milliseconds stall_;
  std::atomic<bool> armed_{false};
  std::atomic<unsigned long> stalls_{0};
  unsigned long syncs_ = 0;  // cycle thread only
};

// A joint trajectory at 100 Hz for `cycles` periods, from a controller loop at a real-time priority, measured
// on both sides of the bus and against a StallMonitor.
TrajectoryRun MasterWithSimulatedDrives::run_trajectory(int cycles) {
  std::vector<double> q(8);
  const auto trajectory = [&q](double t) {
    for (std::size_t i = 0; i < 7; ++i) q[i] = 0.4 * std::sin(2 * std::numbers::pi * 0.25 * t + static_cast<double>(i));
    q[3] = 1.0 + q[3];  // e1 lives in [-0.05, 2.618]
    q[7] = 0.05 + 0.04 * std::sin(2 * std::numbers::pi * 0.5 * t);
  };
  TrajectoryRun r;
  r.cycles = static_cast<unsigned long>(cycles);
  StallMonitor monitor;
  // Move to where the trajectory starts, so tracking is measured on the motion rather than on the first ramp.
  trajectory(0.0);
  master_->set_targets(q);
  wait_for(
      [&](const MasterSnapshot& m) {
        for (std::size_t i = 0; i < 8; ++i)
          if (std::abs(m.nodes[i].position - q[i]) > 1e-4) return false;
        return true;
      },
      3s);
  EXPECT_EQ(testing::sim_query(*sim_, "reset-stats")["ok"], true);  // measure the trajectory only
  const nlohmann::json before = sim_stats();
  master_->reset_stats();
  MasterSnapshot s = master_->snapshot();
  std::vector<unsigned long> missed_before;
  for (const NodeStatus& n : s.nodes) missed_before.push_back(n.missed_tpdo);
  {
    // A controller loop at normal priority on a loaded machine is starved for tens of ms and then sends a target
    // far ahead of where the drives are: that is the test's fault, not the master's. So it runs as a real
    // controller would, and its own oversleeps count as stalls of the machine.
    const RealtimeScope realtime(45);
    if (!realtime.granted()) monitor.report(TrajectoryRun::kMachineStallLimitUs);
    const auto t0 = Clock::now();
    for (int k = 0; k < cycles; ++k) {
      trajectory(0.01 * k);
      try {
        master_->set_targets(q);
      } catch (const CanError& e) {
        r.stop_reason = e.what();
        r.machine_stall_us = monitor.worst_us();
        return r;
      }
      const auto due = t0 + std::chrono::milliseconds(10 * (k + 1));
      std::this_thread::sleep_until(due);
      monitor.report(
          static_cast<long>(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - due).count()));
      master_->snapshot(s);
      // Peak joint speed is 0.4·2π·0.25 ≈ 0.63 rad/s: three cycles of lag are 19 mrad.
      for (std::size_t i = 0; i < 7; ++i)
        r.worst_tracking = std::max(r.worst_tracking, std::abs(s.nodes[i].position - q[i]));
    }
  }
  r.machine_stall_us = monitor.worst_us();
  const nlohmann::json after = sim_stats();
  r.syncs = s.stats.syncs_sent;
  r.sim_syncs = after["syncs"].get<unsigned long>() - before["syncs"].get<unsigned long>();
  r.overruns = s.stats.overruns;
  r.max_lateness_us = s.stats.max_lateness_ns / 1e3;
  r.mean_lateness_us = s.stats.total_lateness_ns / 1e3 / static_cast<double>(std::max(1ul, r.syncs));
  r.counter_gaps = after["sync_counter_gaps"].get<unsigned long>();
  r.max_interval_us = after["max_sync_interval_us"].get<double>();
  for (std::size_t i = 0; i < 8; ++i) {
    r.missed_tpdo += s.nodes[i].missed_tpdo - missed_before[i];
    const auto rpdos = after["nodes"][i]["rpdos"].get<unsigned long>() -
                       before["nodes"][i]["rpdos"].get<unsigned long>();
    if (rpdos + 3 < r.syncs) r.rpdo_shortfall += r.syncs - rpdos;  // a drive not sent its RPDO every cycle
  }
  return r;
}

// Why a timing measurement cannot be judged here, or empty when it can.
std::string MasterWithSimulatedDrives::timing_not_measurable() {
  if (!master_->snapshot().realtime)
    return "the master's cycle thread got no real-time priority (needs CAP_SYS_NICE or an rtprio limit): SYNC "
           "timing is best effort and not measurable";
  if (!StallMonitor().able())
    return "the stall monitor got no real-time priority or CPU pinning: it cannot judge the machine";
  return {};
}

// Acceptance: a joint trajectory at 100 Hz for 10 s with no missed SYNC cycle.
TEST_F(MasterWithSimulatedDrives, TrajectoryAt100HzForTenSecondsMissesNoSyncCycle) {
  bring_up();
  if (const std::string why = timing_not_measurable(); !why.empty()) GTEST_SKIP() << why;
  constexpr int kAttempts = 2;  // 10 s each: keeps test_can near 30 s even when the first one meets a stall
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    const TrajectoryRun r = run_trajectory(1000);
    r.print(("attempt " + std::to_string(attempt)).c_str());
    if (r.ok()) return;
    if (r.master_at_fault()) {
      ADD_FAILURE() << "missed SYNC cycles or tracking while the machine itself ran on time (see the line above)";
      return;
    }
    // The machine stopped running us for longer than a cycle: not the master's doing. Measure again.
    if (!r.stop_reason.empty()) master_->activate();
  }
  GTEST_SKIP() << "the machine stalled for more than a SYNC period in each of " << kAttempts
               << " attempts: timing not measurable here";
}

// The check above catches a master that misses SYNCs: the same measurement with the cycle thread held 30 ms
// before every 100th SYNC (in the transport, the master unchanged) fails, and is put down to the master
// whenever the machine itself ran on time.
TEST_F(MasterWithSimulatedDrives, TrajectoryCheckCatchesAMasterThatMissesSyncs) {
  start_stalling(100, 30ms);
  master_->configure();
  master_->activate();
  if (const std::string why = timing_not_measurable(); !why.empty()) GTEST_SKIP() << why;
  stalling_->arm(true);
  const TrajectoryRun r = run_trajectory(300);
  stalling_->arm(false);
  r.print("with injected stalls");
  EXPECT_GE(stalling_->stalls(), 2u);
  EXPECT_FALSE(r.ok()) << "a master 30 ms late every second passed the check";
  EXPECT_GE(r.max_interval_us, 30000) << "the drives saw the late SYNCs";
  EXPECT_GE(r.max_lateness_us, 15000) << "the master saw its own lateness";
  EXPECT_GE(r.overruns, 1u);
  if (r.machine_stall_us < TrajectoryRun::kMachineStallLimitUs) {
    EXPECT_TRUE(r.master_at_fault()) << "on a machine that ran on time the failure is the master's";
  }
}

// Acceptance: a drive that stops sending heartbeats is detected within its timeout and every joint stops.
TEST_F(MasterWithSimulatedDrives, SilentDriveIsDetectedByHeartbeatTimeoutAndStopsAllJoints) {
  bring_up();
  std::vector<double> goal{0.3, -0.3, 0.3, 0.5, 0.3, 0.3, 0.3, 0.02};
  master_->set_targets(goal);
  std::this_thread::sleep_for(50ms);
  const auto silenced = Clock::now();
  ASSERT_EQ(testing::sim_query(*sim_, "silence 5")["ok"], true);
  const MasterSnapshot s = wait_for([](const MasterSnapshot& m) { return m.mode == MasterMode::stopped; }, 1s);
  const auto detected = Clock::now() - silenced;
  ASSERT_EQ(s.mode, MasterMode::stopped);
  EXPECT_EQ(s.stop_kind, CanErrorKind::heartbeat_lost);
  EXPECT_NE(s.stop_reason.find("left_w0 (node 5)"), std::string::npos) << s.stop_reason;
  EXPECT_GE(detected, config_.heartbeat_timeout - 25ms) << "not before the timeout";
  EXPECT_LT(detected, config_.heartbeat_timeout + config_.heartbeat_period + 3 * config_.sync_period + 20ms)
      << "within the timeout (plus one heartbeat period and a few cycles)";
  std::printf("  silent drive detected after %.1f ms (timeout %lld ms)\n",
              std::chrono::duration<double, std::milli>(detected).count(),
              static_cast<long long>(config_.heartbeat_timeout.count()));
  // The master takes no more targets, and every other drive is quick-stopped and stays where it is.
  try {
    master_->set_targets(goal);
    FAIL() << "targets accepted in safe stop";
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::heartbeat_lost);
  }
  std::this_thread::sleep_for(100ms);
  const nlohmann::json stopped = sim_stats();
  for (const auto& n : stopped["nodes"]) {
    if (n["node"] == 5) continue;
    EXPECT_EQ(n["state"], "quick stop active") << n.dump();
  }
  std::this_thread::sleep_for(100ms);
  const nlohmann::json later = sim_stats();
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_EQ(later["nodes"][i]["position"], stopped["nodes"][i]["position"]) << "node " << i + 1 << " moved";
  EXPECT_FALSE(master_->snapshot().nodes[4].heartbeat_alive);
  EXPECT_THROW(master_->activate(), CanError) << "cannot re-enable while a drive is silent";
}

// Acceptance: a drive in fault goes through fault reset back to operation enabled.
TEST_F(MasterWithSimulatedDrives, DriveFaultStopsTheArmAndFaultResetRecovers) {
  bring_up();
  ASSERT_EQ(testing::sim_query(*sim_, "fault 3 2310")["ok"], true);  // continuous over-current on e0
  MasterSnapshot s = wait_for([](const MasterSnapshot& m) { return m.mode == MasterMode::stopped; }, 1s);
  ASSERT_EQ(s.mode, MasterMode::stopped);
  EXPECT_EQ(s.stop_kind, CanErrorKind::drive_fault);
  EXPECT_NE(s.stop_reason.find("left_e0"), std::string::npos) << s.stop_reason;
  EXPECT_NE(s.stop_reason.find("over-current"), std::string::npos) << "the EMCY is decoded: " << s.stop_reason;
  EXPECT_EQ(s.nodes[2].state, cia402::State::fault);
  EXPECT_EQ(s.nodes[2].last_emcy_code, 0x2310);
  EXPECT_EQ(s.nodes[2].last_emcy_register, 0x03) << "generic + current";
  bool emcy_event = false;
  for (const auto& e : master_->drain_events()) emcy_event = emcy_event || e.find("EMCY left_e0") != std::string::npos;
  EXPECT_TRUE(emcy_event);

  master_->activate();  // fault reset, then the usual walk to operation enabled, for every drive
  s = master_->snapshot();
  ASSERT_EQ(s.mode, MasterMode::running);
  for (const NodeStatus& n : s.nodes) EXPECT_EQ(n.state, cia402::State::operation_enabled);
  EXPECT_EQ(s.nodes[2].last_emcy_code, 0x0000) << "the drive announced the error reset";
  std::vector<double> goal(8, 0.1);
  goal[7] = 0.01;
  master_->set_targets(goal);
  s = wait_for([](const MasterSnapshot& m) { return std::abs(m.nodes[2].position - 0.1) < 1e-5; }, 2s);
  EXPECT_NEAR(s.nodes[2].position, 0.1, 1e-5) << "the recovered joint follows commands again";
}

TEST_F(MasterWithSimulatedDrives, StuckMotorFaultsOnFollowingErrorAndRecovers) {
  bring_up();
  ASSERT_EQ(testing::sim_query(*sim_, "stuck 2 1")["ok"], true);
  std::vector<double> goal(8, 0.0);
  goal[3] = 0.5;
  goal[1] = -0.5;  // s1 cannot move: its following error grows past 0.1 rad
  master_->set_targets(goal);
  MasterSnapshot s = wait_for([](const MasterSnapshot& m) { return m.mode == MasterMode::stopped; }, 2s);
  ASSERT_EQ(s.mode, MasterMode::stopped);
  EXPECT_NE(s.stop_reason.find("following error"), std::string::npos) << s.stop_reason;
  EXPECT_EQ(s.nodes[1].last_emcy_code, 0x8611);
  ASSERT_EQ(testing::sim_query(*sim_, "stuck 2 0")["ok"], true);
  master_->activate();
  EXPECT_EQ(master_->mode(), MasterMode::running);
}

TEST_F(MasterWithSimulatedDrives, MalformedFramesAreCountedAndIgnored) {
  bring_up();
  ASSERT_EQ(testing::sim_query(*sim_, "raw 181 3 01 02 03")["ok"], true);         // TPDO1 with DLC 3
  ASSERT_EQ(testing::sim_query(*sim_, "raw 701 2 05 05")["ok"], true);            // heartbeat with DLC 2
  ASSERT_EQ(testing::sim_query(*sim_, "raw 700 1 05")["ok"], true);               // heartbeat of node 0: no such node
  ASSERT_EQ(testing::sim_query(*sim_, "raw 281 6 0 0 0 0 0 0")["ok"], true);      // TPDO2: dropped by the filters
  ASSERT_EQ(testing::sim_query(*sim_, "rawsize 10")["ok"], true);                 // not a can_frame at all
  ASSERT_EQ(testing::sim_query(*sim_, "raw 185 c 0 0 0 0 0 0 0 0")["ok"], true);  // DLC 12
  const MasterSnapshot s = wait_for(
      [](const MasterSnapshot& m) { return m.stats.malformed_frames >= 4 && m.stats.unknown_frames >= 1; }, 1s);
  EXPECT_EQ(s.stats.malformed_frames, 4u);
  EXPECT_EQ(s.stats.unknown_frames, 1u);
  EXPECT_EQ(s.mode, MasterMode::running) << "bad frames do not move or stop the arm: " << s.stop_reason;
  for (const NodeStatus& n : s.nodes) EXPECT_EQ(n.state, cia402::State::operation_enabled);
  master_->shutdown();  // the cycle thread is done with the transport: its counters can be read
  EXPECT_GE(sim_->bus().stats().frames_filtered, 1u) << "the master's filters let only its COB-IDs through";
}

TEST_F(MasterWithSimulatedDrives, BusOffIsASafeStop) {
  bring_up();
  ASSERT_EQ(testing::sim_query(*sim_, "error-passive")["ok"], true);
  MasterSnapshot s = wait_for([](const MasterSnapshot& m) { return m.stats.error_passive_events > 0; }, 1s);
  EXPECT_EQ(s.mode, MasterMode::running) << "error-passive is a warning";
  ASSERT_EQ(testing::sim_query(*sim_, "bus-off")["ok"], true);
  s = wait_for([](const MasterSnapshot& m) { return m.mode == MasterMode::stopped; }, 1s);
  EXPECT_EQ(s.stop_kind, CanErrorKind::bus_off);
}

TEST_F(MasterWithSimulatedDrives, MissingDriveFailsConfigureNamingIt) {
  start({"--nodes", "1,2,3,4,5,6,7"});  // no gripper on the bus
  try {
    master_->configure();
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::timeout);
    EXPECT_NE(std::string(e.what()).find("left_gripper (node 8)"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("left_w2"), std::string::npos) << "only the missing node is named";
  }
}

TEST_F(MasterWithSimulatedDrives, DeactivateAndShutdownLeaveDrivesDisabled) {
  bring_up();
  master_->deactivate();
  EXPECT_EQ(master_->mode(), MasterMode::configured);
  EXPECT_THROW(master_->set_targets(std::vector<double>(8, 0.0)), CanError);
  master_->shutdown();
  // The drives take the master's last frames in their own time: wait until every one reports disabled.
  auto all_disabled = [&] {
    const nlohmann::json now = sim_stats();
    for (const auto& n : now["nodes"])
      if (n["state"] != "ready to switch on" || n["nmt"] != "pre-operational") return false;
    return true;
  };
  EXPECT_TRUE(grconv::testing::eventually(all_disabled, std::chrono::seconds(10)));
  const nlohmann::json stats = sim_stats();  // named: a range-for over a temporary's member would dangle
  for (const auto& n : stats["nodes"]) {
    EXPECT_EQ(n["state"], "ready to switch on") << n.dump();
    EXPECT_EQ(n["nmt"], "pre-operational") << n.dump();
  }
}

TEST_F(MasterWithSimulatedDrives, SimulatorGoneIsASafeStop) {
  bring_up();
  EXPECT_EQ(sim_->stop(), 0);
  const MasterSnapshot s = wait_for([](const MasterSnapshot& m) { return m.mode == MasterMode::stopped; }, 1s);
  EXPECT_EQ(s.mode, MasterMode::stopped);
  EXPECT_EQ(s.stop_kind, CanErrorKind::peer_closed);
  EXPECT_THROW(master_->activate(), CanError);
}

}  // namespace
}  // namespace grconv::can
