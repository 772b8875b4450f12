// CanRobot behind the controller's RobotInterface, on simulated drives in their own process.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <thread>

#include "can_test_support.hpp"
#include "common/eventually.hpp"
#include "drivers/can/can_robot.hpp"
#include "drivers/can/socketcan_transport.hpp"
#include "drivers/clock/clock.hpp"

extern char** environ;

namespace grconv::can {
namespace {

using namespace std::chrono_literals;

robot::ArmCommand joints(const kin::JointVector& q) {
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = q;
  return c;
}

robot::ArmCommand gripper(double percent_open) {
  robot::ArmCommand c;
  c.send_gripper = true;
  c.gripper_position = percent_open;
  return c;
}

// Reads until every joint is within `tol` of `goal`; the last state read is left in `state`.
bool reaches(robot::RobotInterface& arm, const kin::JointVector& goal, double tol, std::chrono::milliseconds timeout,
             robot::ArmState& state) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (arm.read(0, state) && state.have_joints && (state.q - goal).cwiseAbs().maxCoeff() <= tol) return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

class CanRobotOnSim : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("GRCONV_CAN_DRIVE_SIM", testing::drive_sim_program().c_str(), 1);
    arm_ = make_can_robot("sim", testing::bundled_config());
  }
  std::unique_ptr<CanRobot> arm_;
  robot::ArmState state_;
};

TEST_F(CanRobotOnSim, DrivesTheArmAndTheGripperThroughTheRobotInterface) {
  robot::RobotInterface& arm = *arm_;  // used only through the controller's interface
  EXPECT_STREQ(arm.name(), "can arm");
  EXPECT_THROW(arm.activate(), grconv::Error) << "activate before configure";
  arm.configure(kin::Limb::left);
  arm.activate();
  const kin::JointVector goal = (kin::JointVector() << 0.2, -0.4, 0.6, 0.8, -1.0, 1.2, -1.4).finished();
  arm.write(joints(goal), 0);
  EXPECT_TRUE(reaches(arm, goal, 1e-5, 3s, state_));
  const int64_t before = clock::monotonic_ns();
  ASSERT_TRUE(arm.read(0, state_));
  EXPECT_GE(state_.joints_ns, before) << "stamped on our CLOCK_MONOTONIC when read";
  EXPECT_LE(state_.joints_ns, clock::monotonic_ns());
  EXPECT_GE(state_.gripper_ns, before);
  ASSERT_TRUE(state_.have_gripper);
  arm.write(gripper(25.0), 0);
  ASSERT_TRUE(arm.read(0, state_));
  EXPECT_TRUE(state_.gripper_moving) << "the gripper is far from its new goal";
  // 25 mm at 0.1 m/s: about 0.25 s, however long a loaded machine takes to show it.
  EXPECT_TRUE(grconv::testing::eventually([&] { return arm.read(0, state_) && !state_.gripper_moving; }, 10s));
  ASSERT_TRUE(arm.read(0, state_));
  EXPECT_NEAR(state_.gripper_position, 25.0, 0.01);
  EXPECT_FALSE(state_.gripper_moving);
  EXPECT_TRUE(reaches(arm, goal, 1e-5, 100ms, state_)) << "the gripper moves without disturbing the arm";
  EXPECT_TRUE(arm.fault().empty()) << arm.fault();
  arm.deactivate();
  EXPECT_THROW(arm.write(joints(goal), 0), grconv::Error) << "write while not active";
}

TEST_F(CanRobotOnSim, RefusesBadInput) {
  try {
    arm_->configure(kin::Limb::right);  // the bundled bus is the left arm's
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::config);
    EXPECT_NE(std::string(e.what()).find("'right_s0' is not a node"), std::string::npos) << e.what();
  }
  arm_->configure(kin::Limb::left);
  arm_->activate();
  ASSERT_TRUE(reaches(*arm_, kin::JointVector::Zero(), 10.0, 1s, state_));
  const kin::JointVector held = state_.q;
  kin::JointVector q = kin::JointVector::Zero();
  q[2] = NAN;
  EXPECT_THROW(arm_->write(joints(q), 0), grconv::Error);
  q[2] = 0;
  q[1] = 1.5;  // s1 max is 1.047
  EXPECT_THROW(arm_->write(joints(q), 0), grconv::Error);
  EXPECT_THROW(arm_->write(gripper(120), 0), grconv::Error);
  EXPECT_THROW(arm_->write(gripper(NAN), 0), grconv::Error);
  // Nothing of the refused commands was taken: a gripper goal on its own leaves the joints where they were.
  arm_->write(gripper(50), 0);
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(reaches(*arm_, held, 1e-5, 100ms, state_)) << "a refused joint target was sent after all";
}

TEST_F(CanRobotOnSim, SilentDriveMakesReadReportTheFaultSoTheControllerStops) {
  arm_->configure(kin::Limb::left);
  arm_->activate();
  arm_->write(joints(kin::JointVector::Constant(0.1)), 0);
  ASSERT_NE(arm_->simulator(), nullptr);
  ASSERT_EQ(testing::sim_query(*arm_->simulator(), "silence 2")["ok"], true);
  const auto deadline = std::chrono::steady_clock::now() + 1s;
  bool stopped = false;
  while (!stopped && std::chrono::steady_clock::now() < deadline) {
    stopped = !arm_->read(0, state_);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(stopped) << "read() kept reporting a healthy arm with a drive gone";
  EXPECT_NE(arm_->fault().find("heartbeat"), std::string::npos) << arm_->fault();
  EXPECT_NE(arm_->fault().find("left_s1"), std::string::npos) << arm_->fault();
  try {
    arm_->write(joints(kin::JointVector::Constant(0.1)), 0);
    FAIL() << "write() accepted targets in safe stop";
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::heartbeat_lost);
  }
  EXPECT_FALSE(arm_->drain_events().empty()) << "the master reports the heartbeat loss as an event";
  EXPECT_NO_THROW(arm_->deactivate()) << "after a safe stop the drives are already halted";
}

// A simulator started on its own (`--listen @name`, as a demo would), found by `can:unix:@name`; SIGTERM ends it.
TEST(CanRobotFactory, ConnectsToAListeningSimulator) {
  const std::string address = "@grconv-can-robot-test-" + std::to_string(::getpid());
  std::vector<std::string> args{testing::drive_sim_program(), "--listen", address, "--config",
                                testing::bundled_config()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  std::unique_ptr<CanRobot> arm;
  for (int i = 0; i < 200 && !arm; ++i) {  // until it listens
    try {
      arm = make_can_robot("unix:" + address, testing::bundled_config());
    } catch (const CanError& e) {
      ASSERT_EQ(e.kind(), CanErrorKind::no_such_interface) << e.what();
      std::this_thread::sleep_for(10ms);
    }
  }
  ASSERT_TRUE(arm) << "the simulator never listened at " << address;
  arm->configure(kin::Limb::left);
  arm->activate();
  const kin::JointVector goal = (kin::JointVector() << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7).finished();
  arm->write(joints(goal), 0);
  robot::ArmState state;
  EXPECT_TRUE(reaches(*arm, goal, 1e-5, 2s, state));
  EXPECT_NEAR(state.q[6], 0.7, 1e-5);
  arm.reset();  // deactivates, NMT pre-operational, disconnects: the simulator waits for the next master
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

TEST(CanRobotFactory, NamesWhatIsMissing) {
  if (!socketcan_supported()) {
    try {
      make_can_robot("vcan0", testing::bundled_config());
      FAIL();
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), CanErrorKind::unsupported) << e.what();
    }
  }
  try {
    make_can_robot("unix:@grconv-can-nobody-here", testing::bundled_config());
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::no_such_interface) << e.what();
  }
  EXPECT_THROW(make_can_robot("", testing::bundled_config()), CanError);
  EXPECT_THROW(make_can_robot("sim", "/nonexistent.yaml"), CanError);
}

}  // namespace
}  // namespace grconv::can
