// Ros1Baxter in this process against a real ROS 1 master (Debian's roscore on a free loopback port) and a
// robot played by the test on the Baxter SDK's topics: joint states by name, enabling, the gripper's id and
// calibration, the e-stop, a robot without /robot/state, and read()/write() allocating nothing.
#include <gtest/gtest.h>

#include <baxter_core_msgs/AssemblyState.h>
#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/EndEffectorState.h>
#include <baxter_core_msgs/JointCommand.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "calib/kinematics/baxter.hpp"
#include "common/counting_new.hpp"
#include "common/eventually.hpp"
#include "common/shared_data.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/ros1/baxter_topics.hpp"
#include "drivers/ros1/ros1_baxter.hpp"
#include "model/base/error.hpp"
#include "ros1/ros_master.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using E = baxter_core_msgs::EndEffectorState;

using grconv::clock::wall_ns;

// The robot, as the test plays it: 100 Hz joint states (17 names, alphabetical), robot and gripper states;
// it records what it receives. It enables when asked (unless stopped).
class FakeRobot {
 public:
  explicit FakeRobot(bool publish_state = true) : publish_state_(publish_state) {
    node_.setCallbackQueue(&queue_);
    joints_ = node_.advertise<sensor_msgs::JointState>(ros1::kJointStates, 4);
    state_ = node_.advertise<baxter_core_msgs::AssemblyState>(ros1::kRobotState, 4);
    gripper_ = node_.advertise<E>(ros1::gripper_state_topic(kin::Limb::left), 4);
    subs_.push_back(node_.subscribe(ros1::joint_command_topic(kin::Limb::left), 100, &FakeRobot::on_command, this));
    subs_.push_back(node_.subscribe(ros1::gripper_command_topic(kin::Limb::left), 100, &FakeRobot::on_gripper, this));
    subs_.push_back(node_.subscribe(ros1::kSuperEnable, 10, &FakeRobot::on_enable, this));
    names_ = {"head_nod", "head_pan", "torso_t0"};
    for (const char* l : {"left_", "right_"})
      for (const char* j : {"s0", "s1", "e0", "e1", "w0", "w1", "w2"}) names_.push_back(std::string(l) + j);
    std::sort(names_.begin(), names_.end());
    spinner_.start();
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeRobot() {
    stop_ = true;
    thread_.join();
    spinner_.stop();
  }
  // Position of joint `name` in what we publish: its index in the alphabetical list, / 100.
  double position_of(const std::string& name) const {
    return static_cast<double>(std::find(names_.begin(), names_.end(), name) - names_.begin()) / 100.0;
  }

  std::mutex mutex;
  std::vector<baxter_core_msgs::JointCommand> commands;
  std::vector<int64_t> command_ns;
  std::vector<baxter_core_msgs::EndEffectorCommand> gripper_commands;
  int enables = 0;
  bool enabled = false, stopped = false, calibrated = false, joints_on = true;
  uint32_t gripper_id = 4242;

 private:
  void on_command(const baxter_core_msgs::JointCommand& c) {
    std::lock_guard lock(mutex);
    commands.push_back(c);
    command_ns.push_back(wall_ns());
  }
  void on_gripper(const baxter_core_msgs::EndEffectorCommand& c) {
    std::lock_guard lock(mutex);
    gripper_commands.push_back(c);
    if (c.id == gripper_id && c.command == "calibrate") calibrated = true;
  }
  void on_enable(const std_msgs::Bool& b) {
    std::lock_guard lock(mutex);
    ++enables;
    if (!stopped) enabled = b.data;
  }
  void loop() {
    sensor_msgs::JointState js;
    js.name = names_;
    for (size_t i = 0; i < names_.size(); ++i) js.position.push_back(static_cast<double>(i) / 100.0);
    while (!stop_) {
      baxter_core_msgs::AssemblyState s;
      E g;
      bool on;
      {
        std::lock_guard lock(mutex);
        s.enabled = enabled;
        s.ready = enabled && !stopped;
        s.stopped = stopped;
        s.estop_source = stopped ? baxter_core_msgs::AssemblyState::ESTOP_SOURCE_USER : 0;
        g.id = gripper_id;
        g.calibrated = calibrated ? E::STATE_TRUE : E::STATE_FALSE;
        g.position = 42;
        on = joints_on;
      }
      if (on) joints_.publish(js);
      if (publish_state_) state_.publish(s);
      gripper_.publish(g);
      std::this_thread::sleep_for(10ms);
    }
  }

  bool publish_state_;
  ros::NodeHandle node_;
  ros::CallbackQueue queue_;
  ros::AsyncSpinner spinner_{1, &queue_};
  ros::Publisher joints_, state_, gripper_;
  std::vector<ros::Subscriber> subs_;
  std::vector<std::string> names_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class Ros1BaxterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    GRCONV_REQUIRE_ROSCORE();
    ASSERT_NE(process_master(), nullptr) << "roscore did not start";  // this process's roscpp talks to it
    ros1::init_node("grconv_test");
  }
  static ros1::Ros1BaxterOptions options() {
    ros1::Ros1BaxterOptions o;
    o.node_name = "grconv_test";
    return o;
  }
  // Configures `arm` for the left limb and activates it; true once a read finds the robot enabled, with the
  // limb's joints in `s`.
  static bool activate_left(ros1::Ros1Baxter& arm, robot::ArmState& s) {
    arm.configure(kin::Limb::left);
    arm.activate();
    return eventually([&] { return arm.read(wall_ns(), s) && arm.robot_enabled() && s.have_joints; }, 10s);
  }
};

TEST_F(Ros1BaxterTest, ReadsTheLimbByNameEnablesAndSendsPositionCommands) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  const kin::ArmModel model = kin::baxter_arm(kin::Limb::left);
  for (int i = 0; i < kin::kArmDof; ++i) EXPECT_DOUBLE_EQ(s.q[i], robot.position_of(model.joint_name(i))) << i;
  EXPECT_LT(std::abs(wall_ns() - s.joints_ns), 200'000'000);
  EXPECT_TRUE(s.have_gripper);
  EXPECT_DOUBLE_EQ(s.gripper_position, 42);

  robot::ArmCommand c;
  c.send_joints = true;
  c.q = kin::baxter_neutral();
  for (int k = 0; k < 20; ++k) {
    c.q[0] = 0.01 * k;
    arm.write(c, wall_ns());
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(robot.mutex);
        return !robot.commands.empty() && robot.commands.back().command[0] == 0.19;
      },
      10s));
  std::lock_guard lock(robot.mutex);
  const baxter_core_msgs::JointCommand& last = robot.commands.back();
  EXPECT_EQ(last.mode, baxter_core_msgs::JointCommand::POSITION_MODE);
  ASSERT_EQ(last.names.size(), 7u);
  for (int i = 0; i < kin::kArmDof; ++i) EXPECT_EQ(last.names[static_cast<size_t>(i)], model.joint_name(i));
  for (int i = 1; i < kin::kArmDof; ++i) EXPECT_DOUBLE_EQ(last.command[static_cast<size_t>(i)], c.q[i]);
  EXPECT_GE(robot.enables, 1);
}

TEST_F(Ros1BaxterTest, RefusesBadSetPointsWithNothingSent) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = kin::baxter_neutral();
  EXPECT_THROW(arm.write(c, wall_ns()), Error);  // not active
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  c.q[3] = std::nan("");
  EXPECT_THROW(arm.write(c, wall_ns()), Error);
  c.q = kin::baxter_neutral();
  c.q[1] = 10.0;  // far outside s1's range
  EXPECT_THROW(arm.write(c, wall_ns()), Error);
  std::this_thread::sleep_for(300ms);
  std::lock_guard lock(robot.mutex);
  EXPECT_TRUE(robot.commands.empty());
}

TEST_F(Ros1BaxterTest, GripperUsesTheIdFromItsStateCalibratesOnceAndSendsOneGoPerGoal) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  robot::ArmCommand c;
  c.send_gripper = true;
  c.gripper_position = 0;
  c.gripper_command_id = 1;
  for (int k = 0; k < 30; ++k) {  // the controller repeats the goal every period
    arm.write(c, wall_ns());
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(robot.mutex);
        return std::any_of(robot.gripper_commands.begin(), robot.gripper_commands.end(),
                           [](const auto& g) { return g.command == "go"; });
      },
      10s));
  std::this_thread::sleep_for(300ms);
  std::lock_guard lock(robot.mutex);
  ASSERT_EQ(robot.gripper_commands.size(), 2u);
  EXPECT_EQ(robot.gripper_commands[0].command, "calibrate");
  EXPECT_EQ(robot.gripper_commands[1].command, "go");
  EXPECT_EQ(robot.gripper_commands[1].args, "{\"position\": 0.00}");
  for (const auto& g : robot.gripper_commands) EXPECT_EQ(g.id, 4242u);
  EXPECT_EQ(arm.gripper_id(), 4242u);
}

TEST_F(Ros1BaxterTest, EstopStopsEverythingAndNeverReEnables) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = kin::baxter_neutral();
  int64_t estop_ns = 0;
  bool refused = false;
  // The controller's loop: read, write, 100 Hz; the button is pressed after 0.3 s.
  for (int k = 0; k < 150 && !refused; ++k) {
    if (k == 30) {
      std::lock_guard lock(robot.mutex);
      robot.stopped = true;
      robot.enabled = false;
      estop_ns = wall_ns();
    }
    if (!arm.read(wall_ns(), s)) break;
    try {
      arm.write(c, wall_ns());
    } catch (const Error&) {
      refused = true;
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_FALSE(arm.read(wall_ns(), s));
  EXPECT_NE(arm.fault().find("e-stopped (by the e-stop button)"), std::string::npos) << arm.fault();
  EXPECT_THROW(arm.write(c, wall_ns()), Error);
  std::this_thread::sleep_for(700ms);
  std::lock_guard lock(robot.mutex);
  ASSERT_FALSE(robot.command_ns.empty());
  EXPECT_LE(static_cast<double>(robot.command_ns.back() - estop_ns) * 1e-9, 0.5);
  const int enables = robot.enables;
  robot.stopped = false;  // released: the controller still does not re-enable
  robot.mutex.unlock();
  std::this_thread::sleep_for(1200ms);
  robot.mutex.lock();
  EXPECT_EQ(robot.enables, enables);
}

TEST_F(Ros1BaxterTest, NoRobotStateIsAFaultNamingTheSoftwareVersion) {
  FakeRobot robot(/*publish_state=*/false);
  ros1::Ros1BaxterOptions o = options();
  o.robot_state_timeout_s = 1.0;
  ros1::Ros1Baxter arm(o);
  arm.configure(kin::Limb::left);
  arm.activate();
  robot::ArmState s;
  ASSERT_TRUE(eventually([&] { return !arm.read(wall_ns(), s); }, 5s));
  EXPECT_NE(arm.fault().find("RSDK 1.2"), std::string::npos) << arm.fault();
  std::this_thread::sleep_for(200ms);
  std::lock_guard lock(robot.mutex);
  EXPECT_TRUE(robot.commands.empty());  // never enabled: nothing was sent
}

TEST_F(Ros1BaxterTest, ReadAndWriteAllocateNothingInTheSteadyState) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  robot::ArmCommand c;
  c.send_joints = c.send_gripper = true;
  c.q = kin::baxter_neutral();
  c.gripper_position = 100;
  c.gripper_command_id = 1;
  for (int k = 0; k < 20; ++k) {  // warm up: the first gripper goal, the first events
    arm.read(wall_ns(), s);
    arm.write(c, wall_ns());
    arm.drain_events();
    std::this_thread::sleep_for(10ms);
  }
  // Only this thread's allocations: roscpp's threads deserialise and serialise (and allocate) meanwhile.
  {
    const long probe = t_allocations;
    // A direct call of the replaceable ::operator new: clang may elide a paired new-expression and delete.
    void* p = ::operator new(sizeof(int));
    asm volatile("" : : "g"(p) : "memory");
    ::operator delete(p);
    ASSERT_EQ(t_allocations - probe, 1) << "the allocation counter is not counting";
  }
  const long before = t_allocations;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(arm.read(wall_ns(), s));
    c.q[0] = 0.001 * k;
    arm.write(c, wall_ns());
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(t_allocations - before, 0);
  std::lock_guard lock(robot.mutex);
  EXPECT_GT(robot.commands.size(), 100u);
}

}  // namespace
}  // namespace grconv::testing
