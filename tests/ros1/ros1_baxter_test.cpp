// Ros1Baxter in this process against a real ROS 1 master (Debian's roscore on a free loopback port) and a
// robot played by the test on the Baxter SDK's topics: joint states by name, enabling, the gripper's id and
// calibration, the e-stop, a robot without /robot/state, joint states naming a joint twice or lacking one,
// joint states that count only once the robot is enabled, one joint-state publisher held (a second while the
// first is live, publishing or silent but connected, is a fault, a restarted one is taken; Debian's rostopic
// plays the other nodes), and read()/write() allocating nothing.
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
#include "common/child_process.hpp"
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

// Baxter's limb as the controller claims it: its seven joints and the gripper.
robot::JointLayout baxter_limb(kin::Limb limb) {
  return {std::string(kin::limb_name(limb)), kin::baxter_arm(limb).joint_names(), /*gripper=*/true};
}

robot::JointValues values(const kin::JointVector& q) { return robot::JointValues(q.data(), kin::kArmDof); }

// The robot, as the test plays it: 100 Hz joint states (17 names, alphabetical), robot and gripper states;
// it records what it receives. It enables when asked (unless stopped).
class FakeRobot {
 public:
  // Without `publish_joints` it does not even advertise them: another node plays that part.
  explicit FakeRobot(bool publish_state = true, bool publish_joints = true) : publish_state_(publish_state) {
    node_.setCallbackQueue(&queue_);
    if (publish_joints) joints_ = node_.advertise<sensor_msgs::JointState>(ros1::kJointStates, 4);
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
  bool refuse_enable = false;  // a robot still enabling: requests change nothing
  // When not empty, the joint state published instead of the robot's own (names and positions).
  std::vector<std::string> other_names;
  std::vector<double> other_positions;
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
    if (!stopped && !refuse_enable) enabled = b.data;
  }
  void loop() {
    sensor_msgs::JointState js;
    js.name = names_;
    for (size_t i = 0; i < names_.size(); ++i) js.position.push_back(static_cast<double>(i) / 100.0);
    while (!stop_) {
      baxter_core_msgs::AssemblyState s;
      E g;
      bool on;
      sensor_msgs::JointState other;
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
        other.name = other_names;
        other.position = other_positions;
      }
      if (on && joints_) joints_.publish(other.name.empty() ? js : other);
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
    arm.configure(baxter_limb(kin::Limb::left));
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
  for (int i = 0; i < kin::kArmDof; ++i)
    EXPECT_DOUBLE_EQ(s.q[static_cast<size_t>(i)], robot.position_of(model.joint_name(i))) << i;
  // Stamped at arrival on this process's monotonic clock.
  EXPECT_LT(std::abs(clock::monotonic_ns() - s.joints_ns), 200'000'000);
  EXPECT_TRUE(s.have_gripper);
  EXPECT_DOUBLE_EQ(s.gripper_position, 42);

  robot::ArmCommand c;
  c.send_joints = true;
  c.q = values(kin::baxter_neutral());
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
  for (int i = 1; i < kin::kArmDof; ++i)
    EXPECT_DOUBLE_EQ(last.command[static_cast<size_t>(i)], c.q[static_cast<size_t>(i)]);
  EXPECT_GE(robot.enables, 1);
}

TEST_F(Ros1BaxterTest, RefusesBadSetPointsWithNothingSent) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = values(kin::baxter_neutral());
  EXPECT_THROW(arm.write(c, wall_ns()), Error);  // not active
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  c.q[3] = std::nan("");
  EXPECT_THROW(arm.write(c, wall_ns()), Error);
  c.q = values(kin::baxter_neutral());
  c.q[1] = 10.0;  // far outside s1's range
  EXPECT_THROW(arm.write(c, wall_ns()), Error);
  std::this_thread::sleep_for(300ms);  // time for anything sent to arrive: nothing may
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
  std::this_thread::sleep_for(300ms);  // time for a repeated goal to arrive: none may
  std::lock_guard lock(robot.mutex);
  ASSERT_EQ(robot.gripper_commands.size(), 2u);
  EXPECT_EQ(robot.gripper_commands[0].command, "calibrate");
  EXPECT_EQ(robot.gripper_commands[1].command, "go");
  EXPECT_EQ(robot.gripper_commands[1].args, "{\"position\": 0.00}");
  for (const auto& g : robot.gripper_commands) EXPECT_EQ(g.id, 4242u);
  EXPECT_EQ(arm.gripper_id(), 4242u);
}

// The calibration tour claims no gripper: the arm then neither hears nor calibrates nor commands it.
TEST_F(Ros1BaxterTest, WithoutTheGripperClaimedTheGripperIsLeftAlone) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::JointLayout layout = baxter_limb(kin::Limb::left);
  layout.gripper = false;
  arm.configure(layout);
  arm.activate();
  robot::ArmState s;
  ASSERT_TRUE(eventually([&] { return arm.read(wall_ns(), s) && arm.robot_enabled() && s.have_joints; }, 10s));
  robot::ArmCommand c;
  c.send_gripper = true;
  c.gripper_position = 0;
  try {
    arm.write(c, wall_ns());
    FAIL() << "a gripper command without the gripper claimed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("claimed no gripper"), std::string::npos) << e.what();
  }
  std::this_thread::sleep_for(300ms);  // long enough for a calibrate the arm would send on the gripper's state
  ASSERT_TRUE(arm.read(wall_ns(), s));
  EXPECT_FALSE(s.have_gripper);
  std::lock_guard lock(robot.mutex);
  EXPECT_TRUE(robot.gripper_commands.empty()) << robot.gripper_commands.size() << " gripper commands sent";
}

TEST_F(Ros1BaxterTest, EstopStopsEverythingAndNeverReEnables) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  robot::ArmCommand c;
  c.send_joints = true;
  c.q = values(kin::baxter_neutral());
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
  std::this_thread::sleep_for(700ms);  // time for late commands to arrive: none after 0.5 s
  std::lock_guard lock(robot.mutex);
  ASSERT_FALSE(robot.command_ns.empty());
  EXPECT_LE(static_cast<double>(robot.command_ns.back() - estop_ns) * 1e-9, 0.5);
  const int enables = robot.enables;
  robot.stopped = false;  // released: the controller still does not re-enable
  robot.mutex.unlock();
  std::this_thread::sleep_for(1200ms);  // long enough for a re-enable to be sent: none may
  robot.mutex.lock();
  EXPECT_EQ(robot.enables, enables);
}

TEST_F(Ros1BaxterTest, NoRobotStateIsAFaultNamingTheSoftwareVersion) {
  FakeRobot robot(/*publish_state=*/false);
  ros1::Ros1BaxterOptions o = options();
  o.robot_state_timeout_s = 1.0;
  ros1::Ros1Baxter arm(o);
  arm.configure(baxter_limb(kin::Limb::left));
  arm.activate();
  robot::ArmState s;
  ASSERT_TRUE(eventually([&] { return !arm.read(wall_ns(), s); }, 5s));
  EXPECT_NE(arm.fault().find("RSDK 1.2"), std::string::npos) << arm.fault();
  std::this_thread::sleep_for(200ms);  // time for anything sent to arrive
  std::lock_guard lock(robot.mutex);
  EXPECT_TRUE(robot.commands.empty());  // never enabled: nothing was sent
}

TEST_F(Ros1BaxterTest, JointStatesNamingAJointTwiceOrLackingOneAreRefusedAndCounted) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  const robot::JointValues good = s.q;
  arm.drain_events();
  const uint64_t before = arm.joint_states_ignored();
  {
    std::lock_guard lock(robot.mutex);  // left_s0 twice, the second at another pose
    robot.other_names = {"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2", "left_s0"};
    robot.other_positions = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.9};
  }
  std::vector<std::string> events;
  auto saw = [&](const std::string& text) {
    return eventually(
        [&] {
          for (std::string& e : arm.drain_events()) events.push_back(std::move(e));
          return std::any_of(events.begin(), events.end(),
                             [&](const std::string& e) { return e.find(text) != std::string::npos; });
        },
        10s);
  };
  ASSERT_TRUE(saw("joint state names left_s0 twice"));
  {
    std::lock_guard lock(robot.mutex);  // no left_w2
    robot.other_names = {"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1"};
    robot.other_positions = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  }
  ASSERT_TRUE(saw("joint state lacks left_w2"));
  ASSERT_TRUE(arm.read(wall_ns(), s));  // refused, not a fault: the robot is the only publisher
  for (int i = 0; i < kin::kArmDof; ++i) EXPECT_EQ(s.q[static_cast<size_t>(i)], good[static_cast<size_t>(i)]) << i;
  EXPECT_GE(arm.joint_states_ignored() - before, 2u);
  {
    std::lock_guard lock(robot.mutex);  // the robot's own again: used again
    robot.other_names.clear();
  }
  const int64_t back_ns = clock::monotonic_ns();
  ASSERT_TRUE(eventually([&] { return arm.read(wall_ns(), s) && s.joints_ns > back_ns; }, 10s));
  const uint64_t refused = arm.joint_states_ignored();
  const int64_t later_ns = clock::monotonic_ns();
  ASSERT_TRUE(eventually([&] { return arm.read(wall_ns(), s) && s.joints_ns > later_ns; }, 10s));
  EXPECT_EQ(arm.joint_states_ignored(), refused);
}

TEST_F(Ros1BaxterTest, JointStatesCountOnlyOnceTheRobotIsEnabled) {
  FakeRobot robot;
  {
    std::lock_guard lock(robot.mutex);
    robot.refuse_enable = true;
  }
  ros1::Ros1Baxter arm(options());
  arm.configure(baxter_limb(kin::Limb::left));
  arm.activate();
  robot::ArmState s;
  // Joint states arrive, but the robot is not enabled yet: nothing for the controller to command from.
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(robot.mutex);
        return robot.enables >= 2;  // asked twice (set_super_enable repeats)
      },
      10s));
  ASSERT_TRUE(arm.read(wall_ns(), s));
  EXPECT_FALSE(s.have_joints);
  EXPECT_GT(s.joints_ns, 0) << "joint states were received meanwhile";
  int64_t enabled_ns;
  {
    std::lock_guard lock(robot.mutex);
    robot.refuse_enable = false;
    robot.enabled = true;
    enabled_ns = clock::monotonic_ns();
  }
  ASSERT_TRUE(eventually([&] { return arm.read(wall_ns(), s) && s.have_joints; }, 10s));
  EXPECT_TRUE(arm.robot_enabled());
  EXPECT_GT(s.joints_ns, enabled_ns);  // measured once the robot was enabled
}

// Debian's rostopic publishing the left arm's joints (s0 at `s0`) at 100 Hz: another node on the topic.
std::unique_ptr<ChildProcess> joint_state_node(const TempDir& dir, double s0, const std::string& tag) {
  return std::make_unique<ChildProcess>(
      std::vector<std::string>{"/usr/bin/python3", "/usr/bin/rostopic", "pub", "-r", "100", ros1::kJointStates,
                               "sensor_msgs/JointState",
                               "{name: [left_s0, left_s1, left_e0, left_e1, left_w0, left_w1, left_w2], position: [" +
                                   std::to_string(s0) + ", -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]}"},
      dir / (tag + ".out"), dir / (tag + ".err"));
}

TEST_F(Ros1BaxterTest, ASecondLiveJointStatePublisherIsAFaultNamingBothNodes) {
  if (!std::filesystem::exists("/usr/bin/rostopic")) GTEST_SKIP() << "Debian's python3-rostopic is not installed";
  FakeRobot robot;  // the robot's states and its joint states, from this process's node
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  const robot::JointValues own = s.q;
  TempDir dir;
  auto other = joint_state_node(dir, 0.9, "other");
  ASSERT_TRUE(eventually([&] { return !arm.read(wall_ns(), s); }, 30s)) << ChildProcess::slurp(dir / "other.err");
  const std::string fault = arm.fault();
  EXPECT_NE(fault.find(std::string("two publishers of /robot/joint_states: ") + ros::this_node::getName() +
                       ", the one in use, and /rostopic_"),
            std::string::npos)
      << fault;
  EXPECT_TRUE(s.q == own);  // the other node's pose was never used
  EXPECT_GE(arm.joint_states_ignored(), 1u);
  other->signal(SIGINT);
  other->wait(10s);
}

TEST_F(Ros1BaxterTest, AnotherNodeWhileTheRobotsJointStatesPauseIsStillAFault) {
  if (!std::filesystem::exists("/usr/bin/rostopic")) GTEST_SKIP() << "Debian's python3-rostopic is not installed";
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  const robot::JointValues own = s.q;
  {
    std::lock_guard lock(robot.mutex);
    robot.joints_on = false;  // silent, but still connected: not a restart
  }
  TempDir dir;
  auto other = joint_state_node(dir, 0.9, "other");
  ASSERT_TRUE(eventually([&] { return !arm.read(wall_ns(), s); }, 30s)) << ChildProcess::slurp(dir / "other.err");
  EXPECT_NE(arm.fault().find("2 publishers connected"), std::string::npos) << arm.fault();
  EXPECT_TRUE(s.q == own);
  other->signal(SIGINT);
  other->wait(10s);
}

TEST_F(Ros1BaxterTest, ARestartedJointStatePublisherIsTakenOnceTheFirstIsGone) {
  if (!std::filesystem::exists("/usr/bin/rostopic")) GTEST_SKIP() << "Debian's python3-rostopic is not installed";
  FakeRobot robot(/*publish_state=*/true, /*publish_joints=*/false);  // they come from the rostopic nodes alone
  TempDir dir;
  auto first = joint_state_node(dir, 0.1, "first");
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s) || eventually([&] { return arm.read(wall_ns(), s) && s.have_joints; }, 30s))
      << ChildProcess::slurp(dir / "first.err");
  EXPECT_NEAR(s.q[0], 0.1, 1e-12);
  first->signal(SIGINT);  // rospy unregisters on the way out (its SIGTERM handler does too, if SIGINT is slow)
  int first_exit = first->wait(30s);
  if (first_exit == -1) {
    first->signal(SIGTERM);
    first_exit = first->wait(30s);
  }
  ASSERT_NE(first_exit, -1) << "the first rostopic never exited\n" << ChildProcess::slurp(dir / "first.err");
  auto second = joint_state_node(dir, 0.2, "second");
  ASSERT_TRUE(eventually([&] { return arm.read(wall_ns(), s) && s.q[0] == 0.2; }, 30s))
      << arm.fault() << ChildProcess::slurp(dir / "second.err");
  bool taken = false;
  for (const std::string& e : arm.drain_events()) taken = taken || e.find("joint states now from /rostopic_") == 0;
  EXPECT_TRUE(taken);
  EXPECT_TRUE(arm.fault().empty()) << arm.fault();
  second->signal(SIGINT);
  second->wait(10s);
}

TEST_F(Ros1BaxterTest, ReadAndWriteAllocateNothingInTheSteadyState) {
  FakeRobot robot;
  ros1::Ros1Baxter arm(options());
  robot::ArmState s;
  ASSERT_TRUE(activate_left(arm, s));
  robot::ArmCommand c;
  c.send_joints = c.send_gripper = true;
  c.q = values(kin::baxter_neutral());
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

// The ROS 1 arm is Baxter's: a layout that is not one of its limbs, s0 … w2 in order, is refused at configure()
// naming what it asked for (no master needed); one without the gripper refuses gripper commands.
TEST(Ros1BaxterLayout, TakesOnlyABaxterLimbAndTheGripperOnlyWhenClaimed) {
  ros1::Ros1Baxter arm;
  EXPECT_TRUE(arm.has_gripper());
  const auto refusal = [&](const robot::JointLayout& layout) {
    try {
      arm.configure(layout);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  robot::JointLayout six = baxter_limb(kin::Limb::left);
  six.joints.pop_back();
  EXPECT_NE(refusal(six).find("Baxter's left limb has the joints left_s0 … left_w2 (7, in order); the layout names 6"),
            std::string::npos)
      << refusal(six);
  robot::JointLayout swapped = baxter_limb(kin::Limb::right);
  std::swap(swapped.joints[0], swapped.joints[1]);
  EXPECT_NE(refusal(swapped).find("right_s1, right_s0"), std::string::npos) << refusal(swapped);
  robot::JointLayout middle = baxter_limb(kin::Limb::left);
  middle.arm = "middle";
  EXPECT_NE(refusal(middle).find("limb 'middle'"), std::string::npos) << refusal(middle);
  robot::JointLayout bare = baxter_limb(kin::Limb::left);
  bare.gripper = false;
  EXPECT_EQ(refusal(bare), "accepted");
}

}  // namespace
}  // namespace grconv::testing
