#pragma once
// The controller's grasp input: rt/grconv/grasps, or one camera's rt/<ns>/grconv/grasps (reliable, transient local,
// keep-last 1). Each period poll() takes whatever arrived. An array is used only when
//  - its camera_id is the camera the hand-eye calibration is for (given, or else the first camera id received):
//    another camera's arrays are counted per id and each id is logged once (a mixed topic: two edge nodes without
//    their namespaces);
//  - it comes from the one writer held for that camera (dds::WriterLock): a second live writer with the same id is
//    counted and logged once per writer; a restarted edge node (the old writer gone) is the new source. A newly
//    held writer's first array is not used (first_arrays): on this transient-local topic it may be the newest
//    array a stalled edge node ever wrote, received now however old it is; the next one is;
//  - its capture stamp is no more than dds::kFutureStampTolerance ahead of our wall clock (counted) and newer
//    than the newest used from that source (dds::NewerOnly: duplicates and replays counted).
// Its age is measured from when it was taken, on our CLOCK_MONOTONIC (received_ns), never from its sender's clock.
// Allocates nothing per period while the arrays fit the reserved capacity (a new camera id or writer allocates
// once, to be named).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "calib/task/grasp_plan.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/sample_order.hpp"
#include "drivers/dds/writer_lock.hpp"

namespace grconv::controller {

class GraspInput {
 public:
  // `topic`: the DDS topic of the camera to follow (topics::kGrasps or one under a namespace); `camera_id`: the
  // camera_id its arrays must carry, "" = the first one received.
  GraspInput(const dds::Participant& participant, const std::string& topic, std::string camera_id);
  void poll();

  bool have() const { return arrays_ > 0; }
  uint64_t arrays() const { return arrays_; }            // arrays used so far: a new count is a new array
  uint64_t ignored() const { return order_.ignored(); }  // duplicate or out of order within the source
  int64_t received_ns() const { return received_ns_; }   // CLOCK_MONOTONIC when the newest used array was taken
  int64_t sent_ns() const { return sent_ns_; }           // its source timestamp (sender's clock: latency reports)
  const msg::GraspArray& newest() const { return newest_; }
  const std::vector<task::CameraGrasp>& grasps() const { return grasps_; }  // the newest array's, best first
  uint64_t refused() const { return refused_; }                             // arrays that failed the field checks
  const std::string& camera_id() const { return camera_id_; }  // the camera followed ("" until one is known)
  uint64_t other_camera() const { return other_camera_; }      // arrays of other camera ids, unused
  // Per other camera id, its arrays (the first kMaxNamedCameras ids; the rest only in other_camera()).
  const std::vector<std::pair<std::string, uint64_t>>& other_cameras() const { return other_cameras_; }
  uint64_t other_writer() const { return other_writer_; }  // the camera's arrays from a second live writer, unused
  uint64_t future() const { return future_; }              // stamped too far ahead of our clock, unused
  uint64_t first_arrays() const { return history_; }       // each held writer's first array, unused

  static constexpr size_t kMaxNamedCameras = 16;

 private:
  bool of_our_camera();  // the camera-id check of a valid array
  bool from_held_writer();

  dds::Reader<msg::GraspArray> reader_;
  std::unique_ptr<dds::WriterLock> source_;  // watches reader_
  std::string camera_id_;
  dds::NewerOnly order_;
  msg::GraspArray newest_, in_;
  dds::SampleInfo info_;
  std::vector<task::CameraGrasp> grasps_;
  std::string why_, last_why_;  // why the last array was refused; logged once per new reason
  std::vector<std::pair<std::string, uint64_t>> other_cameras_;
  std::vector<uint64_t> named_writers_;  // second writers already logged
  uint64_t refused_ = 0, other_camera_ = 0, other_writer_ = 0, future_ = 0, history_ = 0;
  uint64_t arrays_ = 0;
  int64_t sent_ns_ = 0, received_ns_ = 0;
};

}  // namespace grconv::controller
