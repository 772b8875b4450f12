#include "grconv-controller/grasp_input.hpp"

#include <cstdio>
#include <utility>

#include "drivers/dds/camera_grasps.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"

namespace grconv::controller {

GraspInput::GraspInput(const dds::Participant& participant, const std::string& topic)
    : reader_(participant, topic, topics::kGraspsQos) {
  grasps_.reserve(64);
}

void GraspInput::poll() {
  while (reader_.try_take(in_, &info_)) {
    if (!msg::valid(in_, &why_)) {  // a sample from another process: every field checked before use
      ++refused_;
      if (why_ != last_why_) std::fprintf(stderr, "[controller] ignoring grasp array: %s\n", why_.c_str());
      last_why_ = why_;
      continue;
    }
    if (!order_.take(in_.header.stamp.to_ns())) continue;
    std::swap(newest_, in_);
    sent_ns_ = info_.source_timestamp_ns;
    ++arrays_;
    msg::to_camera_grasps(newest_, grasps_);
  }
}

}  // namespace grconv::controller
