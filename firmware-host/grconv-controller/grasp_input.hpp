#pragma once
// The controller's grasp input: rt/grconv/grasps, or one camera's rt/<ns>/grconv/grasps (reliable, transient local,
// keep-last 1). Each period poll() takes whatever arrived; an array is used only when its capture stamp is newer than
// the newest used (dds::NewerOnly: a duplicate or an older array from a second publisher is counted and dropped), and
// is then converted for the planner. Allocates nothing per period while the arrays fit the reserved capacity.
#include <cstdint>
#include <string>
#include <vector>

#include "calib/task/grasp_plan.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"

namespace grconv::controller {

class GraspInput {
 public:
  // `topic`: the DDS topic of the camera to follow (topics::kGrasps or one under a namespace).
  GraspInput(const dds::Participant& participant, const std::string& topic);
  void poll();

  bool have() const { return arrays_ > 0; }
  uint64_t arrays() const { return arrays_; }            // arrays used so far: a new count is a new array
  uint64_t ignored() const { return order_.ignored(); }  // duplicate or out of order
  int64_t sent_ns() const { return sent_ns_; }           // the newest array's source timestamp
  const msg::GraspArray& newest() const { return newest_; }
  const std::vector<task::CameraGrasp>& grasps() const { return grasps_; }  // the newest array's, best first
  uint64_t refused() const { return refused_; }                             // arrays that failed the field checks

 private:
  dds::Reader<msg::GraspArray> reader_;
  dds::NewerOnly order_;
  msg::GraspArray newest_, in_;
  dds::SampleInfo info_;
  std::vector<task::CameraGrasp> grasps_;
  std::string why_, last_why_;  // why the last array was refused; logged once per new reason
  uint64_t refused_ = 0;
  uint64_t arrays_ = 0;
  int64_t sent_ns_ = 0;
};

}  // namespace grconv::controller
