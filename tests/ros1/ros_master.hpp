#pragma once
// A real ROS 1 master for one test: Debian's `roscore -p PORT` on a free loopback port, in its own process
// group (roscore starts rosmaster and rosout as children), with ROS_MASTER_URI, ROS_IP=127.0.0.1 and
// ROS_HOME / ROS_LOG_DIR under the test's folder set in this process's environment, which the programs the
// test starts inherit. The whole group is killed on destruction, pass or fail. The fixtures: RosMasterTest,
// a master per test; process_master(), one for a process that calls roscpp itself.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "common/child_process.hpp"
#include "common/program_test.hpp"
#include "common/shared_data.hpp"

extern char** environ;

namespace grconv::testing {

class RosMaster {
 public:
  explicit RosMaster(const std::filesystem::path& dir) {
    port_ = free_port();
    const std::filesystem::path home = dir / "ros";
    std::filesystem::create_directories(home / "log");
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");  // it would win over ROS_IP
    ::setenv("ROS_HOME", home.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (home / "log").c_str(), 1);
    ::setenv("PYTHONPATH", GRCONV_ROS1_PYTHONPATH, 1);  // our generated baxter_core_msgs, for rostopic
    log_ = (dir / "roscore.log").string();
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    const std::string port = std::to_string(port_);
    const char* argv[] = {"/usr/bin/roscore", "-p", port.c_str(), nullptr};
    if (posix_spawn(&pid_, argv[0], &actions, &attr, const_cast<char**>(argv), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  ~RosMaster() {
    if (pid_ <= 0) return;
    resume();               // a test may have stopped it
    ::kill(-pid_, SIGINT);  // roscore shuts its children down on SIGINT
    for (int i = 0; i < 100 && ::waitpid(pid_, nullptr, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(-pid_, SIGKILL);  // whatever is left of the group
    ::waitpid(pid_, nullptr, WNOHANG);
  }
  RosMaster(const RosMaster&) = delete;
  RosMaster& operator=(const RosMaster&) = delete;

  // True once the master accepts connections (roscore takes seconds to start on a loaded machine).
  bool wait_up(std::chrono::seconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<uint16_t>(port_));
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
      ::close(fd);
      if (ok) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  // SIGSTOP / SIGCONT to rosmaster (roscore's child, in a process group of its own): a master that holds its
  // port and answers nothing. stop() is false when there is no rosmaster to stop.
  bool stop() {
    rosmaster_ = find_child(pid_, "rosmaster");
    return rosmaster_ > 0 && ::kill(rosmaster_, SIGSTOP) == 0;
  }
  void resume() {
    if (rosmaster_ > 0) ::kill(rosmaster_, SIGCONT);
    rosmaster_ = -1;
  }
  const std::string& uri() const { return uri_; }
  const std::string& log() const { return log_; }
  bool started() const { return pid_ > 0; }

 private:
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    ::close(fd);
    return ntohs(a.sin_port);
  }

  // The child of `parent` whose command line mentions `name`; -1 if none.
  static pid_t find_child(pid_t parent, const std::string& name) {
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string pid = e.path().filename().string();
      if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream stat(e.path() / "stat");
      std::string line;
      std::getline(stat, line);
      const size_t close = line.rfind(')');  // "pid (comm) state ppid ..."
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 1));
      std::string state;
      pid_t ppid = 0;
      rest >> state >> ppid;
      if (ppid != parent) continue;
      std::ifstream cmd(e.path() / "cmdline");
      const std::string cmdline((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
      if (cmdline.find(name) != std::string::npos) return static_cast<pid_t>(std::stol(pid));
    }
    return -1;
  }

  int port_ = 0;
  pid_t pid_ = -1, rosmaster_ = -1;
  std::string uri_, log_;
};

// Skips the test where Debian's roscore is not installed.
#define GRCONV_REQUIRE_ROSCORE()                                                           \
  do {                                                                                     \
    if (!std::filesystem::exists("/usr/bin/roscore"))                                      \
      GTEST_SKIP() << "Debian's ros-core is not installed (scripts/setup.sh installs it)"; \
  } while (0)

// A test of our programs (ProgramTest) with a master of its own, started in SetUp (which fails when it is not
// up within a minute) in the test's folder and killed in TearDown, pass or fail. A fixture's own SetUp calls
// RosMasterTest::SetUp() last.
class RosMasterTest : public ProgramTest {
 protected:
  std::unique_ptr<RosMaster> master;

  void SetUp() override {
    GRCONV_REQUIRE_ROSCORE();
    master = std::make_unique<RosMaster>(dir.str());
    ASSERT_TRUE(master->started());
    ASSERT_TRUE(master->wait_up(std::chrono::seconds(60))) << "roscore did not start:\n"
                                                           << ChildProcess::slurp(master->log());
  }
  void TearDown() override { master.reset(); }
};

// roscpp binds a process to one master at init: a test process that calls roscpp itself shares one master,
// killed at exit. Null when it did not come up within a minute.
inline const RosMaster* process_master() {
  static TempDir dir;
  static RosMaster master(dir.str());
  static const bool up = master.started() && master.wait_up(std::chrono::seconds(60));
  return up ? &master : nullptr;
}

}  // namespace grconv::testing
