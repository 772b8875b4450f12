// DDS samples as they arrive from another process: the input's first byte picks one of our six message
// types, the rest is the serialized payload a peer's DATA submessage carries (the 4-byte CDR encapsulation
// header, then CDR). It takes Cyclone's own receive path for the generated type: ddsi_serdata_from_ser_iov
// (which checks the CDR against the type: lengths against the data and the IDL bounds, string terminators)
// and ddsi_serdata_to_sample (what dds_take does); then our decode, the receivers' field checks
// (drivers/dds/received.hpp) and what each receiver does with an accepted sample: the controller's joint
// extraction and grasp planner, grconv-sim-baxter's command checks, grconv-echo's JSON line.
// Checks: a decoded sample keeps every IDL bound; what valid() accepts meets its contract (restated here);
// a refusal says why; our writer accepts again every sample a reader accepted; echo's line is valid JSON.
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "calib/task/grasp_plan.hpp"
#include "calib/task/pick_place_config.hpp"
#include "grconv-controller/camera_grasps.hpp"
#include "drivers/dds/json.hpp"
#include "drivers/dds/received.hpp"
#include "calib/kinematics/baxter.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "fuzz/dds_wire.hpp"

namespace {

using namespace grconv;

void require(bool ok) {
  if (!ok) __builtin_trap();
}

bool finite_all(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The contract of valid(), restated independently of drivers/dds/received.cpp.
void accepted(const msg::GraspArray& m) {
  require(m.grasps.size() <= msg::kMaxGrasps && m.header.stamp.nanosec < 1'000'000'000u);
  static const task::PickPlaceConfig config;
  static const task::GraspPlanner planner(config);
  for (const msg::Grasp& g : m.grasps) {
    require(std::isfinite(g.u) && std::isfinite(g.v) && std::isfinite(g.quality) &&
            std::abs(g.angle) <= std::numbers::pi / 2 + 1e-6);
    if (g.depth_valid) require(std::isfinite(g.x) && std::isfinite(g.y) && g.z > 0 && std::isfinite(g.z));
  }
  std::vector<task::CameraGrasp> grasps;
  msg::to_camera_grasps(m, grasps);  // as grconv-controller converts them
  const task::PlanResult r = planner.plan(grasps, planner.config().home_rad);
  if (r.plan) {
    for (const auto& q : r.plan->approach) require(q.allFinite());
    const task::CameraGrasp& chosen = grasps.at(size_t(r.plan->index));
    require(chosen.depth_valid && chosen.p_camera.allFinite());
  }
}

void accepted(const msg::JointState& m) {
  require(m.name.size() <= msg::kMaxStateJoints && m.position.size() == m.name.size());
  require(finite_all(m.position) && finite_all(m.velocity) && finite_all(m.effort));
  static robot::LimbJoints limb(
      kin::baxter_arm(kin::Limb::left).joint_names());  // kept across inputs: exercises its name-index cache
  const kin::JointVector sevens = kin::JointVector::Constant(7.0);
  robot::JointValues q(sevens.data(), kin::kArmDof);
  std::string why;
  if (limb.extract(m.name, m.position, q, &why)) require(q.all_finite() && q.size() == size_t(kin::kArmDof));
  else require(!why.empty());
}

void accepted(const msg::GripperState& m) {
  require(m.position >= 0 && m.position <= 100 && m.force >= 0 && m.force <= 100);
}

void accepted(const msg::JointCommand& m) {
  require(m.names.size() == m.command.size() && m.names.size() <= msg::kMaxCommandJoints && finite_all(m.command));
  require(m.mode >= msg::JointCommand::position && m.mode <= msg::JointCommand::raw_position);
}

void accepted(const msg::GripperCommand& m) {
  require(m.position >= 0 && m.position <= 100 && m.force >= 0 && m.force <= 100);
  require(m.command >= msg::GripperCommand::go && m.command <= msg::GripperCommand::calibrate);
}

void accepted(const msg::EdgeStatus& m) {
  require(std::isfinite(m.uptime_s) && m.uptime_s >= 0 && m.camera_rate_hz >= 0 && m.publish_rate_hz >= 0);
}

template <class Msg>
std::string json_line(const Msg& m) {
  return nlohmann::json(m).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

template <class Msg>
void receive(fuzz::WireEndpoint<Msg>& endpoint, const uint8_t* data, size_t size) {
  using Traits = msg::Traits<Msg>;
  const ddsi_sertype* type = endpoint.sertype();
  ddsrt_iovec_t iov;
  iov.iov_base = const_cast<uint8_t*>(data);
  iov.iov_len = size;
  ddsi_serdata* sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size);
  if (!sd) return;  // Cyclone drops it: no reader ever sees this sample
  void* sample = ddsi_sertype_alloc_sample(type);
  const bool delivered = ddsi_serdata_to_sample(sd, sample, nullptr, nullptr);
  ddsi_serdata_unref(sd);
  if (delivered) {
    Msg m;
    Traits::decode(*static_cast<const typename Traits::CType*>(sample), m);
    // The JSON line grconv-echo prints must parse back.
    const std::string line = json_line(m);
    require(!nlohmann::json::parse(line, nullptr, false).is_discarded());
    // Whatever a reader accepted, our writer must be able to send on (a bridge, a replay), unchanged.
    typename Traits::CType c{};
    typename Traits::Scratch scratch;
    try {
      Traits::encode(m, c, scratch);
    } catch (const Error&) {
      __builtin_trap();
    }
    Msg again;
    Traits::decode(c, again);
    require(json_line(again) == line);
    std::string why;
    if (msg::valid(m, &why)) accepted(m);
    else require(!why.empty());
  }
  ddsi_sertype_free_sample(type, sample, DDS_FREE_ALL);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fuzz::WireTypes types;
  if (size < 1) return 0;
  const uint8_t* payload = data + 1;
  const size_t n = size - 1;
  try {
    switch (data[0] % 6) {
      case 0: receive(types.get<msg::GraspArray>(), payload, n); break;
      case 1: receive(types.get<msg::EdgeStatus>(), payload, n); break;
      case 2: receive(types.get<msg::JointCommand>(), payload, n); break;
      case 3: receive(types.get<msg::JointState>(), payload, n); break;
      case 4: receive(types.get<msg::GripperCommand>(), payload, n); break;
      default: receive(types.get<msg::GripperState>(), payload, n); break;
    }
  } catch (const Error&) {
  }
  return 0;
}
