// CanJointSink behind the controller's JointCommandSink interface, on simulated drives in their own process.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <thread>

#include "can_test_support.hpp"
#include "drivers/can/can_joint_sink.hpp"
#include "drivers/can/socketcan_transport.hpp"

extern char** environ;

namespace grconv::can {
namespace {

using namespace std::chrono_literals;

const std::vector<std::string> kLeftArm{"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"};

class CanJointSinkOnSim : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("GRCONV_CAN_DRIVE_SIM", testing::drive_sim_program().c_str(), 1);
    sink_ = make_can_joint_sink("sim", testing::bundled_config());
  }
  // Polls read_positions until every joint is within `tol` of `goal`.
  bool reaches(const std::vector<double>& goal, double tol, std::chrono::milliseconds timeout) {
    std::vector<double> q(goal.size());
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (sink_->read_positions(q)) {
        bool ok = true;
        for (std::size_t i = 0; i < q.size(); ++i) ok = ok && std::abs(q[i] - goal[i]) <= tol;
        if (ok) return true;
      }
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  std::unique_ptr<CanJointSink> sink_;
};

TEST_F(CanJointSinkOnSim, DrivesTheArmThroughTheJointSinkInterface) {
  robot::JointCommandSink& sink = *sink_;  // used only through the controller's interface
  EXPECT_STREQ(sink.name(), "can joint sink");
  EXPECT_THROW(sink.activate(), grconv::Error) << "activate before configure";
  sink.configure(kLeftArm);
  sink.activate();
  const std::vector<double> goal{0.2, -0.4, 0.6, 0.8, -1.0, 1.2, -1.4};
  sink.write(goal, 0);
  EXPECT_TRUE(reaches(goal, 1e-5, 3s));
  ASSERT_TRUE(sink_->has_gripper());
  sink_->write_gripper(25.0);
  std::this_thread::sleep_for(500ms);  // 25 mm at 0.1 m/s
  EXPECT_NEAR(sink_->read_gripper(), 25.0, 0.01);
  EXPECT_TRUE(reaches(goal, 1e-5, 100ms)) << "the gripper moves without disturbing the arm";
  sink.deactivate();
  EXPECT_THROW(sink.write(goal, 0), grconv::Error) << "write while not active";
}

TEST_F(CanJointSinkOnSim, RefusesBadInput) {
  EXPECT_THROW(sink_->configure(std::vector<std::string>{"left_s0", "left_s0"}), grconv::Error);
  try {
    sink_->configure(std::vector<std::string>{"left_s0", "right_s0"});
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::config);
    EXPECT_NE(std::string(e.what()).find("'right_s0' is not a node"), std::string::npos) << e.what();
  }
  sink_->configure(kLeftArm);
  sink_->activate();
  EXPECT_THROW(sink_->write(std::vector<double>(6, 0.0), 0), grconv::Error) << "six positions for seven joints";
  std::vector<double> q(7, 0.0);
  q[2] = NAN;
  EXPECT_THROW(sink_->write(q, 0), grconv::Error);
  q[2] = 0;
  q[1] = 1.5;  // s1 max is 1.047
  EXPECT_THROW(sink_->write(q, 0), grconv::Error);
  EXPECT_THROW(sink_->write_gripper(120), grconv::Error);
}

TEST_F(CanJointSinkOnSim, SilentDriveMakesWriteFailSoTheControllerStops) {
  sink_->configure(kLeftArm);
  sink_->activate();
  sink_->write(std::vector<double>(7, 0.1), 0);
  ASSERT_NE(sink_->simulator(), nullptr);
  ASSERT_EQ(testing::sim_query(*sink_->simulator(), "silence 2")["ok"], true);
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  bool refused = false;
  while (!refused && std::chrono::steady_clock::now() < deadline) {
    try {
      sink_->write(std::vector<double>(7, 0.1), 0);
      std::this_thread::sleep_for(10ms);
    } catch (const CanError& e) {
      refused = true;
      EXPECT_EQ(e.kind(), CanErrorKind::heartbeat_lost);
      EXPECT_NE(std::string(e.what()).find("left_s1"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(refused) << "write() kept accepting targets with a drive gone";
}

// A simulator started on its own (`--listen @name`, as a demo would), found by `can:unix:@name`; SIGTERM ends it.
TEST(CanJointSinkFactory, ConnectsToAListeningSimulator) {
  const std::string address = "@grconv-can-sink-test-" + std::to_string(::getpid());
  std::vector<std::string> args{testing::drive_sim_program(), "--listen", address, "--config", testing::bundled_config()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  std::unique_ptr<CanJointSink> sink;
  for (int i = 0; i < 200 && !sink; ++i) {  // until it listens
    try {
      sink = make_can_joint_sink("unix:" + address, testing::bundled_config());
    } catch (const CanError& e) {
      ASSERT_EQ(e.kind(), CanErrorKind::no_such_interface) << e.what();
      std::this_thread::sleep_for(10ms);
    }
  }
  ASSERT_TRUE(sink) << "the simulator never listened at " << address;
  sink->configure(kLeftArm);
  sink->activate();
  const std::vector<double> goal{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  sink->write(goal, 0);
  std::vector<double> q(7);
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < deadline && !(sink->read_positions(q) && std::abs(q[6] - 0.7) < 1e-5))
    std::this_thread::sleep_for(5ms);
  EXPECT_NEAR(q[6], 0.7, 1e-5);
  sink.reset();  // deactivates, NMT pre-operational, disconnects: the simulator waits for the next master
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

TEST(CanJointSinkFactory, NamesWhatIsMissing) {
  if (!socketcan_supported()) {
    try {
      make_can_joint_sink("vcan0", testing::bundled_config());
      FAIL();
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), CanErrorKind::unsupported) << e.what();
    }
  }
  try {
    make_can_joint_sink("unix:@grconv-can-nobody-here", testing::bundled_config());
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::no_such_interface) << e.what();
  }
  EXPECT_THROW(make_can_joint_sink("", testing::bundled_config()), CanError);
  EXPECT_THROW(make_can_joint_sink("sim", "/nonexistent.yaml"), CanError);
  EXPECT_THROW(make_can_joint_sink("sim", "", "middle"), CanError) << "limb must be left or right";
}

}  // namespace
}  // namespace grconv::can
