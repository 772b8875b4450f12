// grconv-sim-baxter: a simulated Baxter on DDS. Takes JointCommand (position mode) for either limb,
// applies the joint position and speed limits and first-order joint dynamics, moves the grippers at a
// fixed rate, and publishes JointState (both limbs) and GripperState at a fixed rate. Reports the
// end-effector pose (forward kinematics) on stderr and, with --record, as JSON lines.
// --ros1 serves the Baxter SDK's ROS 1 topics instead, with the same dynamics (ros1_sim.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/joint_dynamics.hpp"
#include "common/stop_signal.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"
#include "grconv-sim-baxter/sim_options.hpp"
#include "model/base/error.hpp"

namespace {

using namespace grconv;

using sim::Options;

// One simulated limb: its dynamics, gripper, and DDS endpoints.
struct SimLimb {
  kin::Limb limb;
  kin::ArmModel arm;
  kin::FirstOrderJoints joints;
  kin::SimulatedGripper gripper;
  std::vector<std::string> names;
  std::unique_ptr<dds::Reader<msg::JointCommand>> command_reader;
  std::unique_ptr<dds::Reader<msg::GripperCommand>> gripper_reader;
  std::unique_ptr<dds::Writer<msg::GripperState>> gripper_writer;
  msg::JointCommand command;
  msg::GripperCommand gripper_command;
  msg::GripperState gripper_state;
  uint32_t applied_command_id = 0;
  std::vector<std::string> command_names;  // the last command's names, resolved into command_index
  std::vector<int> command_index;
  uint64_t commands = 0, rejected = 0, gripper_rejected = 0;
  std::string refusal, last_rejection, last_gripper_rejection;

  SimLimb(const dds::Participant& p, kin::Limb l, const Options& o)
      : limb(l),
        arm(kin::baxter_arm(l, o.hand_to_tip_m)),
        joints(arm, o.tau_s, kin::baxter_neutral()),
        gripper(o.gripper_rate, 100.0),
        names(arm.joint_names()) {
    const bool left = l == kin::Limb::left;
    const auto topic = [&](const char* name) { return topics::in_namespace(o.robot_namespace, name); };
    command_reader = std::make_unique<dds::Reader<msg::JointCommand>>(
        p, topic(left ? topics::kLeftJointCommand : topics::kRightJointCommand), topics::kCommandQos);
    gripper_reader = std::make_unique<dds::Reader<msg::GripperCommand>>(
        p, topic(left ? topics::kLeftGripperCommand : topics::kRightGripperCommand), topics::kCommandQos);
    gripper_writer = std::make_unique<dds::Writer<msg::GripperState>>(
        p, topic(left ? topics::kLeftGripperState : topics::kRightGripperState), topics::kStateQos);
    gripper_state.gripper = std::string(kin::limb_name(l)) + "_gripper";
    gripper_state.enabled = gripper_state.calibrated = gripper_state.ready = true;
  }

  void reject(const std::string& why) {
    ++rejected;
    if (why != last_rejection)
      std::fprintf(stderr, "[sim-baxter] %s: rejected joint command: %s\n", std::string(kin::limb_name(limb)).c_str(),
                   why.c_str());
    last_rejection = why;
  }

  void reject_gripper(const std::string& why) {
    ++gripper_rejected;
    if (why != last_gripper_rejection)
      std::fprintf(stderr, "[sim-baxter] %s: rejected gripper command: %s\n", std::string(kin::limb_name(limb)).c_str(),
                   why.c_str());
    last_gripper_rejection = why;
  }

  // Applies the newest valid command; a command naming a subset of the joints moves only those. Every field
  // is checked before use (drivers/dds/received.hpp), then the joint names against this limb's.
  void take_commands() {
    while (command_reader->try_take(command)) {
      if (!msg::valid(command, &refusal)) {
        reject(refusal);
        continue;
      }
      if (command.mode != msg::JointCommand::position) {
        reject("mode " + std::to_string(command.mode) + " (only position mode is simulated)");
        continue;
      }
      if (command.names != command_names) {  // resolve once per name list, not per sample
        command_index.clear();
        for (const auto& n : command.names) {
          size_t i = 0;
          while (i < names.size() && names[i] != n) ++i;
          command_index.push_back(i == names.size() ? -1 : static_cast<int>(i));
        }
        command_names = command.names;
      }
      kin::JointVector target = joints.target();
      bool ok = true;
      for (size_t k = 0; k < command.names.size() && ok; ++k) {
        if (command_index[k] < 0) {
          reject("unknown joint '" + command.names[k] + "'");
          ok = false;
        } else {
          target[command_index[k]] = command.command[k];
        }
      }
      if (!ok) continue;
      joints.set_target(target);  // clamped to the joint limits
      ++commands;
    }
    while (gripper_reader->try_take(gripper_command)) {
      if (!msg::valid(gripper_command, &refusal)) {
        reject_gripper(refusal);
        continue;
      }
      if (gripper_command.gripper != gripper_state.gripper) {
        reject_gripper("addressed to '" + gripper_command.gripper + "'");
        continue;
      }
      switch (gripper_command.command) {
        case msg::GripperCommand::go: gripper.command(gripper_command.position); break;
        case msg::GripperCommand::stop: gripper.command(gripper.position()); break;
        case msg::GripperCommand::calibrate: gripper_state.calibrated = true; break;
        default: continue;  // valid() admits only the three commands
      }
      gripper_state.force = gripper_command.force;
      if (gripper_command.command_id != applied_command_id) {
        applied_command_id = gripper_command.command_id;
        const Eigen::Isometry3d tcp = kin::forward_kinematics(arm, joints.position());
        std::fprintf(stderr, "[sim-baxter] %s gripper → %.0f; end effector at (%.4f, %.4f, %.4f) m\n",
                     std::string(kin::limb_name(limb)).c_str(), gripper.target(), tcp.translation().x(),
                     tcp.translation().y(), tcp.translation().z());
      }
    }
  }

  void publish_gripper(int64_t wall) {
    gripper_state.header.stamp = msg::Time::from_ns(wall);
    gripper_state.position = gripper.position();
    gripper_state.moving = gripper.moving();
    gripper_state.gripping = false;  // no objects are simulated
    gripper_state.missed = !gripper.moving() && gripper.position() <= 0.0;
    gripper_state.command_id = applied_command_id;
    gripper_writer->write(gripper_state, wall);
  }
};

nlohmann::json pose_json(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {t.translation().x(), t.translation().y(), t.translation().z(), q.x(), q.y(), q.z(), q.w()};
}

int run(const Options& o) {
  const dds::Participant participant(o.domain >= 0 ? static_cast<uint32_t>(o.domain) : dds::default_domain());
  SimLimb left(participant, kin::Limb::left, o), right(participant, kin::Limb::right, o);
  SimLimb* limbs[] = {&left, &right};
  dds::Writer<msg::JointState> state_writer(participant, topics::in_namespace(o.robot_namespace, topics::kJointStates),
                                            topics::kStateQos);
  msg::JointState state;
  state.header.frame_id = "";
  for (SimLimb* l : limbs) state.name.insert(state.name.end(), l->names.begin(), l->names.end());
  state.position.assign(state.name.size(), 0.0);
  state.velocity.assign(state.name.size(), 0.0);
  state.effort.assign(state.name.size(), 0.0);
  std::ofstream record;
  if (!o.record.empty()) {
    record.open(o.record);
    if (!record) throw Error(o.record + ": cannot write");
  }
  std::fprintf(stderr, "[sim-baxter] running at %.0f Hz, joint time constant %.3f s, gripper %.0f %%/s; topics %s\n",
               o.rate_hz, o.tau_s, o.gripper_rate, topics::in_namespace(o.robot_namespace, "rt/robot/...").c_str());

  const double dt = 1.0 / o.rate_hz;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(dt));
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  auto last = start;
  double last_report = -1.0;
  while (!program::stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - start).count();
    if (o.duration_s > 0 && t >= o.duration_s) break;
    const double step = std::chrono::duration<double>(now - last).count();
    last = now;
    for (SimLimb* l : limbs) {
      l->take_commands();
      l->joints.step(step);
      l->gripper.step(step);
    }
    const int64_t wall = dds::wall_time_ns();
    state.header.stamp = msg::Time::from_ns(wall);
    for (size_t k = 0; k < 2; ++k) {
      for (int i = 0; i < kin::kArmDof; ++i) {
        state.position[k * kin::kArmDof + static_cast<size_t>(i)] = limbs[k]->joints.position()[i];
        state.velocity[k * kin::kArmDof + static_cast<size_t>(i)] = limbs[k]->joints.velocity()[i];
      }
    }
    state_writer.write(state, wall);
    for (SimLimb* l : limbs) l->publish_gripper(wall);
    if (record.is_open() || (o.verbose && t - last_report >= 1.0)) {
      nlohmann::json line;
      line["t"] = t;
      line["wall_ns"] = wall;
      for (SimLimb* l : limbs) {
        const Eigen::Isometry3d tcp = kin::forward_kinematics(l->arm, l->joints.position());
        line[std::string(kin::limb_name(l->limb))] = {
            {"q", std::vector<double>(l->joints.position().data(), l->joints.position().data() + kin::kArmDof)},
            {"qd", std::vector<double>(l->joints.velocity().data(), l->joints.velocity().data() + kin::kArmDof)},
            {"target", std::vector<double>(l->joints.target().data(), l->joints.target().data() + kin::kArmDof)},
            {"tcp", pose_json(tcp)},
            {"gripper", l->gripper.position()},
            {"gripper_target", l->gripper.target()}};
      }
      if (record.is_open()) record << line.dump() << "\n";
      if (o.verbose && t - last_report >= 1.0) {
        const auto& p = line["left"]["tcp"];
        std::fprintf(stderr, "[sim-baxter %7.2f] left tcp (%.3f, %.3f, %.3f) m, gripper %.0f\n", t, p[0].get<double>(),
                     p[1].get<double>(), p[2].get<double>(), left.gripper.position());
        last_report = t;
      }
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  record.flush();
  std::fprintf(stderr, "[sim-baxter] stopped: %llu left / %llu right commands applied, %llu / %llu rejected\n",
               static_cast<unsigned long long>(left.commands), static_cast<unsigned long long>(right.commands),
               static_cast<unsigned long long>(left.rejected), static_cast<unsigned long long>(right.rejected));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grconv-sim-baxter: a simulated Baxter (both limbs and grippers) on DDS"};
  Options o;
  app.add_option("--rate", o.rate_hz, "Simulation and publishing rate in Hz")
      ->check(CLI::Range(1.0, 2000.0))
      ->capture_default_str();
  app.add_option("--tau", o.tau_s, "Joint time constant in seconds (first-order lag)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--gripper-rate", o.gripper_rate, "Gripper speed in position units (0–100) per second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--hand-to-tip", o.hand_to_tip_m, "Hand → gripper tip (m) for the reported end-effector pose")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--record", o.record,
                 "Write the state (joints, end-effector pose, gripper; with --ros1 also the joint commands applied) as "
                 "JSON lines, one per tick");
  app.add_option("--domain", o.domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--namespace", o.robot_namespace,
                 "DDS: serve the topics under rt/NS/robot/... (a ROS 2 namespace), so several arms share one domain");
  app.add_flag("--verbose,-v", o.verbose, "Print the end-effector pose once a second");
  app.add_flag("--ros1", o.ros1,
               "Serve the Baxter SDK's ROS 1 topics (master at $ROS_MASTER_URI) instead of DDS; SIGUSR1 presses the "
               "e-stop, SIGUSR2 pauses or resumes the joint states");
  app.add_option("--gripper-id", o.gripper_id, "ROS 1: the id both grippers report (commands must carry it)")
      ->capture_default_str();
  app.add_option("--enable-delay", o.enable_delay_s,
                 "ROS 1: report enabled this many seconds after the first enable request (a robot slow to enable)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  program::stop_on_signals();
  try {
    if (o.ros1 && !o.robot_namespace.empty()) throw grconv::Error("--namespace is for the DDS topics, not --ros1");
    if (o.ros1) {
#ifdef GRCONV_WITH_ROS1
      return sim::run_ros1(o);
#else
      throw grconv::Error("--ros1: this build has no ROS 1 support (GRCONV_WITH_ROS1=OFF)");
#endif
    }
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-sim-baxter: error: %s\n", e.what());
    return 1;
  }
}
