// DDS samples as the controller receives them (drivers/dds messages and camera_grasps, drivers/robot/limb_joints,
// calib/task/grasp_plan): a JointState or a GraspArray built from the input goes through the C struct
// decode, the sample-order gate, the joint extraction and the grasp planner, as in grconv-controller.
// Checks: decode reproduces the sample, accepted joints are finite, a plan is only made of finite joints.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <limits>

#include "calib/task/grasp_plan.hpp"
#include "calib/task/pick_place_config.hpp"
#include "grconv-controller/camera_grasps.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"
#include "calib/kinematics/baxter.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "model/base/error.hpp"

namespace {

using namespace grconv;

double any_double(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return in.ConsumeFloatingPoint<double>();
    default: return in.ConsumeFloatingPointInRange<double>(-4.0, 4.0);
  }
}

// A DDS string is NUL-terminated: it cannot carry an embedded NUL, so none is generated.
std::string dds_string(FuzzedDataProvider& in) {
  std::string s = in.ConsumeRandomLengthString(12);
  std::erase(s, '\0');
  return s;
}

const char* const kNames[] = {"left_s0", "left_s1", "left_e0",  "left_e1",  "left_w0",
                              "left_w1", "left_w2", "right_s0", "head_pan", "torso_t0"};

void joint_state(FuzzedDataProvider& in, robot::LimbJoints& limb, dds::NewerOnly& order) {
  msg::JointState s;
  s.header.stamp = msg::Time::from_ns(in.ConsumeIntegral<int64_t>() / 4);
  const size_t names = in.ConsumeIntegralInRange<size_t>(0, 12);
  for (size_t i = 0; i < names; ++i)
    s.name.push_back(in.ConsumeBool() ? kNames[in.ConsumeIntegralInRange<size_t>(0, 9)] : dds_string(in));
  const size_t positions = in.ConsumeBool() ? names : in.ConsumeIntegralInRange<size_t>(0, 12);
  for (size_t i = 0; i < positions; ++i) s.position.push_back(any_double(in));
  msg::Traits<msg::JointState>::CType c{};
  msg::NamesScratch scratch;
  msg::Traits<msg::JointState>::encode(s, c, scratch);
  msg::JointState got;
  msg::Traits<msg::JointState>::decode(c, got);
  if (got.name != s.name || got.position.size() != s.position.size()) __builtin_trap();
  if (!order.newer(got.header.stamp.to_ns())) return;
  const kin::JointVector sevens = kin::JointVector::Constant(7.0);
  robot::JointValues q(sevens.data(), kin::kArmDof);
  std::string why;
  if (limb.extract(got.name, got.position, q, &why)) {
    if (!q.all_finite() || q.size() != size_t(kin::kArmDof))
      __builtin_trap();  // only finite joints may reach the controller
    order.accept(got.header.stamp.to_ns());
  } else if (why.empty()) {
    __builtin_trap();  // a refusal always says why
  }
}

void grasp_array(FuzzedDataProvider& in, const task::GraspPlanner& planner) {
  msg::GraspArray a;
  a.frame_number = in.ConsumeIntegral<uint64_t>();
  a.camera_id = dds_string(in);
  const size_t n = in.ConsumeIntegralInRange<size_t>(0, 4);
  for (size_t i = 0; i < n; ++i) {
    msg::Grasp g;
    g.u = float(any_double(in));
    g.v = float(any_double(in));
    g.angle = float(any_double(in));
    g.quality = float(any_double(in));
    g.x = float(in.ConsumeBool() ? any_double(in) : in.ConsumeFloatingPointInRange<double>(-0.3, 0.3));
    g.y = float(in.ConsumeBool() ? any_double(in) : in.ConsumeFloatingPointInRange<double>(-0.3, 0.3));
    g.z = float(in.ConsumeBool() ? any_double(in) : in.ConsumeFloatingPointInRange<double>(0.3, 1.2));
    g.depth_valid = in.ConsumeBool();
    a.grasps.push_back(g);
  }
  msg::Traits<msg::GraspArray>::CType c{};
  msg::GraspArrayScratch scratch;
  msg::Traits<msg::GraspArray>::encode(a, c, scratch);
  msg::GraspArray got;
  msg::Traits<msg::GraspArray>::decode(c, got);
  if (got.grasps.size() != a.grasps.size() || got.frame_number != a.frame_number) __builtin_trap();
  std::vector<task::CameraGrasp> grasps;
  msg::to_camera_grasps(got, grasps);  // as grconv-controller converts them
  const task::PlanResult r = planner.plan(grasps, planner.config().home_rad);
  if (r.plan) {
    for (const auto& q : r.plan->approach)
      if (!q.allFinite()) __builtin_trap();
    const task::CameraGrasp& chosen = grasps.at(size_t(r.plan->index));
    if (!chosen.depth_valid || !chosen.p_camera.allFinite()) __builtin_trap();  // planned on a bad point
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static robot::LimbJoints limb(
      kin::baxter_arm(kin::Limb::left).joint_names());  // kept across inputs: exercises the name-index cache
  static const task::PickPlaceConfig config;
  static const task::GraspPlanner planner(config);
  dds::NewerOnly order;
  FuzzedDataProvider in(data, size);
  try {
    while (in.remaining_bytes() > 0) {
      if (in.ConsumeBool()) joint_state(in, limb, order);
      else grasp_array(in, planner);
    }
  } catch (const Error&) {
  }
  return 0;
}
