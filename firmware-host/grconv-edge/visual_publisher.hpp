#pragma once
// The edge node's pictures for people: the overlay image (rt/<ns>/grconv/overlay, sensor_msgs/Image rgb8) and
// the RViz markers (rt/<ns>/grconv/markers, visualization_msgs/MarkerArray), each at most at its own rate, on a
// thread of their own. The frame thread only offers each frame after publishing its grasps: when a picture is
// due and the visual thread is idle, the frame's colour image and grasps are copied into a staging slot (into
// buffers kept from the last time, so nothing is allocated once warm); otherwise the offer returns at once. It
// never waits for the visual thread: a lock held by it makes the offer skip that frame.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core/mat.hpp>

#include "drivers/camera/frame.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"
#include "grconv-edge/grasp_markers.hpp"
#include "grconv-edge/grasp_overlay.hpp"
#include "grconv_grasps.h"
#include "sensor_msgs.h"

namespace grconv::edge {

// Where the same samples also go (grconv-edge --ros1-publish: drivers/ros1/visuals): the overlay and markers as
// they are written to DDS, and with `grasps` set every frame's grasp array staged, unless the visual thread is
// busy with a picture when it comes.
struct VisualSinks {
  std::function<void(const grconv_msgs_msg_dds__GraspArray_&)> grasps;
  std::function<void(const sensor_msgs_msg_dds__Image_&)> overlay;
  std::function<void(const visualization_msgs_msg_dds__MarkerArray_&)> markers;
};

struct VisualOptions {
  double overlay_rate_hz = 5;  // 0: no overlay topic
  double markers_rate_hz = 5;  // 0: no markers topic
  OverlayOptions overlay;
  std::string overlay_topic, markers_topic;  // empty: topics::kOverlay / kMarkers
  VisualSinks sinks;
};

class VisualPublisher {
 public:
  // Creates the writers of the enabled topics; throws grconv::Error for a negative or non-finite rate.
  VisualPublisher(const dds::Participant& participant, const VisualOptions& options);
  ~VisualPublisher();  // stops and joins
  VisualPublisher(const VisualPublisher&) = delete;
  VisualPublisher& operator=(const VisualPublisher&) = delete;

  bool enabled() const { return overlay_writer_ || markers_writer_ || options_.sinks.grasps; }
  void start();
  void stop();
  // The frame thread, after its grasps went out (grasps.latency.total_ms is the frame's latency).
  void offer(const camera::Frame& frame, const msg::GraspArray& grasps);

  uint64_t overlays_published() const { return overlays_.load(); }
  uint64_t markers_published() const { return markers_.load(); }
  std::string error() const;  // the visual thread's last failure ("" when none); the frame path goes on

 private:
  struct Staged {
    cv::Mat rgb;
    msg::GraspArray grasps;
    bool overlay = false, markers = false, every_frame = false;  // what is due
  };
  void loop();
  void publish(Staged& s);

  VisualOptions options_;
  int64_t overlay_period_ns_ = 0, markers_period_ns_ = 0;
  int64_t next_overlay_ns_ = 0, next_markers_ns_ = 0;  // frame thread only
  std::unique_ptr<dds::RawWriter> overlay_writer_, markers_writer_;
  Staged staged_, working_;
  OverlayImage overlay_;
  GraspMarkers marker_builder_;
  msg::Traits<msg::GraspArray>::Scratch grasps_scratch_;
  sensor_msgs_msg_dds__Image_ image_msg_{};

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false, stop_ = false;
  std::string error_;
  std::atomic<uint64_t> overlays_{0}, markers_{0};
  std::thread thread_;
};

}  // namespace grconv::edge
