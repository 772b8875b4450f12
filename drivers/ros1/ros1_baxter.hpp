#pragma once
// A real Baxter through its SDK's ROS 1 topics, as Rethink's own baxter_interface drives it:
//  - joint set-points: JointCommand (POSITION_MODE) on /robot/limb/<limb>/joint_command, one per write();
//  - joint states: /robot/joint_states, indexed by name (the robot sends head, torso and both arms), from one
//    publishing node, the first one heard: another node's joint states are never used, and are a fault while
//    that node is live (a restarted driver, the first one silent and disconnected, is taken instead); a state
//    naming a joint twice or lacking one of the limb's is refused; every one is stamped with its arrival on
//    this process's CLOCK_MONOTONIC, and read() reports have_joints only for those that arrived once the
//    robot was enabled, so the controller's first command is the pose measured then;
//  - enabling: Bool true on /robot/set_super_enable at activate(); /robot/state (AssemblyState) watched:
//    stopped (e-stop), error or disabled → fault, nothing more is sent, and it never re-enables by itself;
//  - the gripper: EndEffectorCommand with the id from EndEffectorState, `calibrate` once if needed, then
//    `go` with {"position": P};
//  - a master that does not answer getPid within master_timeout_s (asked every master_check_period_s over
//    our own XML-RPC call with a deadline: roscpp's calls have none), or no /robot/state at all (an RSDK 1.1
//    robot's has another md5) → fault; after a lost master, deactivate() points roscpp at a refusing port so
//    that its unregistering calls fail at once rather than wait forever; stale joint states are the
//    controller's watchdog's to judge from joints_ns.
//
// Threads: roscpp's callbacks run on a spinner thread of our own queue and copy what they receive into a
// fixed-size snapshot under a mutex; publishing runs on a sender thread that write() wakes. So read() and
// write() only copy fixed-size data under the mutex: they allocate nothing and never wait on the network,
// while roscpp's deserialisation and serialisation (which allocate) stay off the control thread.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "calib/kinematics/arm_model.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::ros1 {

struct Ros1BaxterOptions {
  std::string node_name = "grconv_controller";
  double master_check_period_s = 0.25;  // how often the master is asked whether it is still there
  double master_timeout_s = 1.0;        // a master that takes longer to answer is lost
  double source_gap_s = 0.5;            // a joint-state publisher silent this long may have restarted
  double enable_repeat_s = 0.5;         // set_super_enable is repeated this often until the robot is enabled
  double robot_state_timeout_s = 5.0;   // no /robot/state this long after activate(): fault
};

class Ros1Baxter final : public robot::RobotInterface {
 public:
  explicit Ros1Baxter(Ros1BaxterOptions options = {});
  ~Ros1Baxter() override;
  Ros1Baxter(const Ros1Baxter&) = delete;
  Ros1Baxter& operator=(const Ros1Baxter&) = delete;

  // The layout must be one of Baxter's limbs: `arm` "left" or "right" and its seven joints in order, s0 … w2
  // (its position limits are the ones checked in write()). Throws grconv::Error naming what differs. Without
  // the gripper claimed its topics are neither subscribed nor advertised.
  void configure(const robot::JointLayout& layout) override;
  // Throws grconv::Error when no master answers at ROS_MASTER_URI.
  void activate() override;
  bool read(int64_t now_ns, robot::ArmState& state) override;
  void write(const robot::ArmCommand& command, int64_t now_ns) override;
  void deactivate() override;
  const char* name() const override { return "ros1"; }
  const std::string& fault() const override { return fault_seen_; }
  bool has_gripper() const override { return true; }  // Baxter's electric gripper, on either limb
  std::vector<std::string> drain_events() override;
  // Another node's joint states, and states refused (a joint named twice or missing, non-finite, …).
  uint64_t joint_states_ignored() const override;

  // What the robot reported last (for logs and tests).
  uint32_t gripper_id() const;
  bool robot_enabled() const;

  // One serialized message on a subscribed topic as roscpp delivers it, deserialised and handed to the topic's
  // callback on the caller's thread, with no master needed (configure() first). For the fuzz target
  // (fuzz/fuzz_ros1_baxter.cpp). False when roscpp would drop the message as not deserialisable.
  enum class Topic { joint_states, robot_state, gripper_state };
  bool deliver_serialized(Topic topic, const uint8_t* data, size_t size);

 private:
  struct Impl;
  void sender_loop();
  void master_loop();

  Ros1BaxterOptions options_;
  std::unique_ptr<Impl> impl_;
  kin::Limb limb_ = kin::Limb::left;
  robot::JointLayout layout_;
  bool configured_ = false, active_ = false;
  int64_t activated_ns_ = 0;
  std::string fault_seen_;  // the control thread's copy of the fault, taken by read()
  kin::JointVector lower_, upper_;
  std::thread sender_, master_watch_;
};

}  // namespace grconv::ros1
