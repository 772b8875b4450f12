// grconv-controller with `--joint-sink can:unix:ADDR`: the controller brings up and commands the simulated CiA 402
// drives (their own process, listening on a seqpacket address); when one drive stops sending heartbeats the sink
// refuses further commands, the controller exits with a fault, and every other drive stays halted.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "can_test_support.hpp"
#include "common/can_bus_files.hpp"
#include "common/loopback_dds.hpp"
#include "common/shared_data.hpp"
#include "drivers/can/bus_config.hpp"
#include "drivers/dds/domain_lease.hpp"

extern char** environ;

namespace grconv::can {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// A child process with its stdin/stdout on pipes (or stdout/stderr to files); killed if the test bails out.
class Child {
 public:
  Child(std::vector<std::string> args, bool pipes, const std::string& out_file = {}, const std::string& err_file = {}) {
    int in[2] = {-1, -1}, out[2] = {-1, -1};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (pipes) {
      if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe2");
      posix_spawn_file_actions_adddup2(&fa, in[0], 0);
      posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    }
    if (!out_file.empty())
      posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (!err_file.empty())
      posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (pipes) {
      ::close(in[0]);
      ::close(out[1]);
      to_ = in[1];
      from_ = out[0];
    }
    if (rc != 0) throw std::runtime_error("posix_spawn " + args[0] + ": " + std::strerror(rc));
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (to_ >= 0) ::close(to_);
    if (from_ >= 0) ::close(from_);
  }
  // One control line → one JSON reply line (the drive simulator's --control protocol).
  json query(const std::string& line) {
    const std::string l = line + "\n";
    if (::write(to_, l.data(), l.size()) != static_cast<ssize_t>(l.size())) throw std::runtime_error("write to child");
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    for (auto nl = buffer_.find('\n'); nl == std::string::npos; nl = buffer_.find('\n')) {
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("no reply to '" + line + "'");
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        char buf[4096];
        const ssize_t r = ::read(from_, buf, sizeof buf);
        if (r <= 0) throw std::runtime_error("child closed its output");
        buffer_.append(buf, static_cast<size_t>(r));
      }
    }
    const size_t nl = buffer_.find('\n');
    const std::string reply = buffer_.substr(0, nl);
    buffer_.erase(0, nl + 1);
    return json::parse(reply);
  }
  // Exit status (or -1 if still running after `timeout`).
  int wait(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return status_;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return status_;
      }
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      std::this_thread::sleep_for(10ms);
    }
  }
  void signal(int sig) { ::kill(pid_, sig); }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  int to_ = -1, from_ = -1;
  std::string buffer_;
};

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// True once a socket is bound to the abstract address: Linux lists those in /proc/net/unix as "@name".
bool abstract_socket_bound(const std::string& address) {
  std::ifstream f("/proc/net/unix");
  std::string line;
  while (std::getline(f, line))
    if (line.ends_with(" " + address)) return true;
  return false;
}

TEST(ControllerOnCanSink, EnablesTheDrivesAndStopsAllJointsWhenADriveGoesSilent) {
  grconv::testing::use_loopback_dds();
  const dds::DomainLease lease;  // a DDS domain of our own (the controller still listens for grasps)
  const grconv::testing::TempDir dir;
  const std::string address = "@grconv-controller-can-test-" + std::to_string(::getpid());
  Child sim({testing::drive_sim_program(), "--listen", address, "--config", testing::bundled_config(), "--control"},
            true);
  // The controller connects once at start: it must find the simulator already listening (a slow start,
  // e.g. under the sanitizers, would otherwise be a refused connection).
  const auto listen_deadline = std::chrono::steady_clock::now() + 10s;
  while (!abstract_socket_bound(address) && std::chrono::steady_clock::now() < listen_deadline)
    std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(abstract_socket_bound(address)) << "the simulator never listened at " << address;
  Child controller({std::string(GRCONV_BIN_DIR) + "/grconv-controller", "--joint-sink", "can:unix:" + address,
                    "--can-config", testing::bundled_config(), "--limb", "left", "--timeout", "20"},
                   false, dir / "summary.json", dir / "controller.log");
  // The controller connects, brings the bus up and enables every drive; with no grasps yet it holds the arm
  // where it is, writing its set-points each control period.
  json stats;
  bool enabled = false;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!enabled && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    if (controller.wait(0ms) >= 0) break;  // (exited early: the log says why)
    try {
      stats = sim.query("stats");  // answers once the controller's master has connected
    } catch (const std::exception&) {
      continue;
    }
    enabled = stats["nodes"].size() == 8;
    for (const auto& n : stats["nodes"]) enabled = enabled && n["state"] == "operation enabled";
  }
  ASSERT_TRUE(enabled) << "the controller never enabled the drives; controller log:\n"
                       << read_all(dir / "controller.log");
  std::this_thread::sleep_for(200ms);  // a few control periods of set-points
  EXPECT_EQ(controller.wait(0ms), -1) << "the controller is running: " << read_all(dir / "controller.log");

  ASSERT_EQ(sim.query("silence 3")["ok"], true);  // left_e0 stops sending heartbeats (and everything else)
  const int rc = controller.wait(3s);
  const std::string log = read_all(dir / "controller.log");
  ASSERT_EQ(rc, 3) << "the controller exits with a fault; log:\n" << log;
  EXPECT_NE(log.find("joint sink fault, stopping"), std::string::npos) << log;
  EXPECT_NE(log.find("left_e0"), std::string::npos) << log;
  const json summary = json::parse(read_all(dir / "summary.json"));
  EXPECT_EQ(summary["result"], "fault");
  EXPECT_EQ(summary["joint_sink"], "can:unix:" + address);
  EXPECT_NE(summary["fault"].get<std::string>().find("heartbeat lost"), std::string::npos) << summary.dump();

  // Safe halt: no drive moves any more, and none was left with its power stage enabled.
  const json halted = sim.query("stats");
  std::this_thread::sleep_for(200ms);
  const json later = sim.query("stats");
  for (size_t i = 0; i < halted["nodes"].size(); ++i) {
    if (halted["nodes"][i]["node"] == 3) continue;  // the silent one hears nothing either
    EXPECT_NE(halted["nodes"][i]["state"], "operation enabled") << halted["nodes"][i].dump();
    EXPECT_EQ(later["nodes"][i]["position"], halted["nodes"][i]["position"]) << "node " << i + 1 << " moved";
  }
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.wait(3s), 0);
}

TEST(ControllerOnCanSink, RejectsAnUnknownSink) {
  grconv::testing::use_loopback_dds();
  const dds::DomainLease lease;
  const grconv::testing::TempDir dir;
  Child controller({std::string(GRCONV_BIN_DIR) + "/grconv-controller", "--joint-sink", "serial:/dev/ttyS0"}, false,
                   dir / "out", dir / "err");
  EXPECT_EQ(controller.wait(10s), 1);
  EXPECT_NE(read_all(dir / "err").find("--joint-sink 'serial:/dev/ttyS0'"), std::string::npos) << read_all(dir / "err");
}

// The controller's kinematic model is Baxter's seven-joint limb: a bus of three drives is refused at start-up,
// before the bus is brought up, naming both joint lists.
TEST(ControllerOnCanSink, RefusesABusWhoseJointsAreNotTheLimbs) {
  grconv::testing::use_loopback_dds();
  const dds::DomainLease lease;
  const grconv::testing::TempDir dir;
  const std::string bus = grconv::testing::write_file(dir / "three.yaml", grconv::testing::three_joint_bus_yaml());
  Child controller({std::string(GRCONV_BIN_DIR) + "/grconv-controller", "--joint-sink", "can:sim", "--can-config", bus},
                   false, dir / "out", dir / "err");
  EXPECT_EQ(controller.wait(20s), 1);
  const std::string err = read_all(dir / "err");
  EXPECT_NE(err.find("can arm has 3 joints (x, y, yaw), but the controller's kinematic model, Baxter's left limb, "
                     "has 7 (left_s0 … left_w2)"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace grconv::can
