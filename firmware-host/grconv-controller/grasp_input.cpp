#include "grconv-controller/grasp_input.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "grconv-controller/camera_grasps.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"

namespace grconv::controller {

GraspInput::GraspInput(const dds::Participant& participant, const std::string& topic, std::string camera_id)
    : reader_(participant, topic, topics::kGraspsQos),
      source_(std::make_unique<dds::WriterLock>(reader_.entity())),
      camera_id_(std::move(camera_id)) {
  grasps_.reserve(64);
  other_cameras_.reserve(kMaxNamedCameras);
  named_writers_.reserve(16);
}

bool GraspInput::of_our_camera() {
  if (camera_id_.empty()) {
    camera_id_ = in_.camera_id;
    std::fprintf(stderr,
                 "[controller] following camera '%s' (the first camera id received; --camera-id or the hand-eye "
                 "file's camera_id names it)\n",
                 camera_id_.c_str());
  }
  if (in_.camera_id == camera_id_) return true;
  ++other_camera_;
  const auto it = std::find_if(other_cameras_.begin(), other_cameras_.end(),
                               [&](const auto& c) { return c.first == in_.camera_id; });
  if (it != other_cameras_.end()) {
    ++it->second;
  } else if (other_cameras_.size() < kMaxNamedCameras) {
    other_cameras_.emplace_back(in_.camera_id, 1);
    std::fprintf(stderr,
                 "[controller] ignoring grasp arrays of camera '%s' on this topic: the calibration is for camera '%s' "
                 "(a second edge node without its namespace?)\n",
                 in_.camera_id.c_str(), camera_id_.c_str());
  }
  return false;
}

bool GraspInput::from_held_writer() {
  const uint64_t held = source_->held();
  switch (source_->admit(info_.publication_handle)) {
    case dds::WriterLock::Verdict::same: return true;
    case dds::WriterLock::Verdict::first:
      ++history_;  // possibly the writer's transient-local history: its age on our clock is unknown
      return false;
    case dds::WriterLock::Verdict::replaced:
      std::fprintf(stderr, "[controller] grasps of camera '%s': %s replaces %s, which is gone\n", camera_id_.c_str(),
                   source_->describe(source_->held()).c_str(), source_->describe(held).c_str());
      order_.new_source();
      ++history_;
      return false;
    case dds::WriterLock::Verdict::other: break;
  }
  ++other_writer_;
  if (std::find(named_writers_.begin(), named_writers_.end(), info_.publication_handle) == named_writers_.end() &&
      named_writers_.size() < named_writers_.capacity()) {
    named_writers_.push_back(info_.publication_handle);
    std::fprintf(stderr, "[controller] ignoring grasp arrays of camera '%s' from a second live %s (following %s)\n",
                 camera_id_.c_str(), source_->describe(info_.publication_handle).c_str(),
                 source_->describe(held).c_str());
  }
  return false;
}

void GraspInput::poll() {
  while (reader_.try_take(in_, &info_)) {
    if (!msg::valid(in_, &why_)) {  // a sample from another process: every field checked before use
      ++refused_;
      if (why_ != last_why_) std::fprintf(stderr, "[controller] ignoring grasp array: %s\n", why_.c_str());
      last_why_ = why_;
      continue;
    }
    if (!of_our_camera() || !from_held_writer()) continue;
    const int64_t stamp = in_.header.stamp.to_ns();
    if (dds::stamped_in_future(stamp, info_.reception_ns)) {
      if (future_++ == 0)
        std::fprintf(stderr,
                     "[controller] ignoring grasp arrays stamped %.3f s ahead of this host's clock (more than %.1f s: "
                     "camera '%s''s clock is off)\n",
                     static_cast<double>(stamp - info_.reception_ns) * 1e-9,
                     static_cast<double>(dds::kFutureStampTolerance.count()) * 1e-9, camera_id_.c_str());
      continue;
    }
    if (!order_.take(stamp)) continue;
    std::swap(newest_, in_);
    sent_ns_ = info_.source_timestamp_ns;
    received_ns_ = info_.received_mono_ns;
    ++arrays_;
    msg::to_camera_grasps(newest_, grasps_);
  }
}

}  // namespace grconv::controller
