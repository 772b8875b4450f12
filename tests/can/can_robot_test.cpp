// CanRobot behind the controller's RobotInterface, on simulated drives in their own process.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "calib/kinematics/baxter.hpp"
#include "can_test_support.hpp"
#include "common/can_bus_files.hpp"
#include "common/eventually.hpp"
#include "common/shared_data.hpp"
#include "drivers/can/can_robot.hpp"
#include "drivers/can/socketcan_transport.hpp"
#include "drivers/clock/clock.hpp"

extern char** environ;

namespace grconv::can {
namespace {

using namespace std::chrono_literals;

// A Baxter limb's joints (the bundled bus's), as the controller claims them from its kinematic model.
robot::JointLayout baxter_limb(kin::Limb limb, bool gripper = true) {
  return {std::string(kin::limb_name(limb)), kin::baxter_arm(limb).joint_names(), gripper};
}

robot::ArmCommand joints(const double* q, size_t n) {
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = robot::JointValues(q, n);
  return c;
}
robot::ArmCommand joints(const kin::JointVector& q) { return joints(q.data(), kin::kArmDof); }

// The state's joints as the model's vector (the bundled bus: seven).
kin::JointVector vec(const robot::JointValues& q) {
  EXPECT_EQ(q.size(), size_t(kin::kArmDof));
  return Eigen::Map<const kin::JointVector>(q.data());
}

robot::ArmCommand gripper(double percent_open) {
  robot::ArmCommand c;
  c.send_gripper = true;
  c.gripper_position = percent_open;
  return c;
}

// Reads until every joint is within `tol` of `goal` (as many values as the layout has joints); the last state
// read is left in `state`.
bool reaches(robot::RobotInterface& arm, const double* goal, size_t n, double tol, std::chrono::milliseconds timeout,
             robot::ArmState& state) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (arm.read(0, state) && state.have_joints && state.q.size() == n) {
      double worst = 0;
      for (size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(state.q[i] - goal[i]));
      if (worst <= tol) return true;
    }
    std::this_thread::sleep_for(5ms);
  }
  return false;
}
bool reaches(robot::RobotInterface& arm, const kin::JointVector& goal, double tol, std::chrono::milliseconds timeout,
             robot::ArmState& state) {
  return reaches(arm, goal.data(), kin::kArmDof, tol, timeout, state);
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
  arm.configure(baxter_limb(kin::Limb::left));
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
    arm_->configure(baxter_limb(kin::Limb::right));  // the bundled bus is the left arm's
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::config);
    EXPECT_NE(std::string(e.what()).find("'right_s0' is not a node"), std::string::npos) << e.what();
  }
  arm_->configure(baxter_limb(kin::Limb::left));
  arm_->activate();
  ASSERT_TRUE(reaches(*arm_, kin::JointVector::Zero(), 10.0, 1s, state_));
  const kin::JointVector held = vec(state_.q);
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
  arm_->configure(baxter_limb(kin::Limb::left));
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

// Three joints claimed in an order of the controller's own (the bus's is x, y, yaw): set-points and positions
// follow the layout, by name; the arm has no gripper, so claiming one is refused at configure() and a gripper
// command at write().
TEST(CanRobotLayout, DrivesAThreeJointArmWithoutAGripper) {
  ::setenv("GRCONV_CAN_DRIVE_SIM", testing::drive_sim_program().c_str(), 1);
  const grconv::testing::TempDir dir;
  const std::string config = grconv::testing::write_file(dir / "three_joint_bus.yaml",
                                                         grconv::testing::three_joint_bus_yaml());
  std::unique_ptr<CanRobot> can = make_can_robot("sim", config);
  robot::RobotInterface& arm = *can;
  EXPECT_EQ(arm.hardware_joints(), (std::vector<std::string>{"x", "y", "yaw"}));
  EXPECT_FALSE(arm.has_gripper());
  try {
    arm.configure({"", {"yaw", "x", "y"}, /*gripper=*/true});
    FAIL() << "a gripper claimed on a bus without one";
  } catch (const CanError& e) {
    EXPECT_NE(std::string(e.what()).find("claims a gripper, but the bus has no *_gripper node"), std::string::npos)
        << e.what();
  }
  arm.configure({"", {"yaw", "x", "y"}, /*gripper=*/false});
  arm.activate();
  const double goal[3] = {0.5, 0.3, 0.2};  // yaw, x, y
  arm.write(joints(goal, 3), 0);
  robot::ArmState state;
  ASSERT_TRUE(reaches(arm, goal, 3, 1e-5, 5s, state)) << "the three drives did not reach their targets";
  EXPECT_FALSE(state.have_gripper);
  // Each value went to the drive of its name: the simulator's positions by node, in counts (1 µm for x and y).
  const nlohmann::json drives = testing::sim_query(*can->simulator(), "stats")["nodes"];
  ASSERT_EQ(drives.size(), 3u) << drives.dump();
  EXPECT_EQ(drives[0]["node"], 1);
  EXPECT_NEAR(drives[0]["position"].get<double>(), 300000, 20) << "x: " << drives.dump();
  EXPECT_NEAR(drives[1]["position"].get<double>(), 200000, 20) << "y: " << drives.dump();
  robot::ArmCommand open;
  open.send_gripper = true;
  open.gripper_position = 100;
  try {
    arm.write(open, 0);
    FAIL() << "a gripper command on an arm configured without one";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("claimed no gripper"), std::string::npos) << e.what();
  }
  const kin::JointVector seven = kin::JointVector::Zero();
  try {
    arm.write(joints(seven), 0);
    FAIL() << "seven set-points for three joints";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("7 set-points for 3 joints"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(reaches(arm, goal, 3, 1e-5, 100ms, state)) << "a refused command moved the arm";
  EXPECT_TRUE(arm.fault().empty()) << arm.fault();
  arm.deactivate();
}

TEST(CanRobotLayout, RefusesLayoutsThatDoNotFitTheBus) {
  ::setenv("GRCONV_CAN_DRIVE_SIM", testing::drive_sim_program().c_str(), 1);
  std::unique_ptr<CanRobot> arm = make_can_robot("sim", testing::bundled_config());
  EXPECT_TRUE(arm->has_gripper());
  EXPECT_EQ(arm->hardware_joints(), kin::baxter_arm(kin::Limb::left).joint_names()) << "every node but the gripper";
  const auto refusal = [&](const robot::JointLayout& layout) {
    try {
      arm->configure(layout);
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), CanErrorKind::config) << e.what();
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal({"", {}, false}).find("names no joint"), std::string::npos);
  EXPECT_NE(refusal({"", {"left_s0", "left_s1", "left_s0"}, false}).find("'left_s0' twice"), std::string::npos);
  EXPECT_NE(refusal({"", {"left_s0", ""}, false}).find("joint 1 has no name"), std::string::npos);
  EXPECT_NE(refusal({"", std::vector<std::string>(robot::kMaxJoints + 1, "j"), false}).find("more than 16"),
            std::string::npos);
  EXPECT_NE(refusal({"", {"left_s0", "left_gripper"}, false}).find("'left_gripper' is not a node"), std::string::npos)
      << "the gripper node is the gripper interface, not a joint";
  // A subset of the bus's joints is a layout too: the rest are held where they are.
  EXPECT_EQ(refusal({"", {"left_w2", "left_s0"}, false}), "accepted");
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
  arm->configure(baxter_limb(kin::Limb::left));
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
