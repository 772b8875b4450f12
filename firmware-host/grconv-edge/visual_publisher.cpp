#include "grconv-edge/visual_publisher.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "drivers/dds/viz_topics.hpp"
#include "model/base/error.hpp"

namespace grconv::edge {
namespace {

char kRgb8[] = "rgb8";

int64_t period_ns(double rate_hz, const char* option) {
  if (!std::isfinite(rate_hz) || rate_hz < 0) throw Error(std::string(option) + " must be a rate in Hz >= 0");
  return rate_hz > 0 ? int64_t(1e9 / rate_hz) : 0;
}

}  // namespace

VisualPublisher::VisualPublisher(const dds::Participant& participant, const VisualOptions& options)
    : options_(options),
      overlay_period_ns_(period_ns(options.overlay_rate_hz, "--overlay-rate")),
      markers_period_ns_(period_ns(options.markers_rate_hz, "--markers-rate")) {
  if (overlay_period_ns_ > 0)
    overlay_writer_ = std::make_unique<dds::RawWriter>(participant, &sensor_msgs_msg_dds__Image__desc,
                                                       options_.overlay_topic.empty() ? topics::kOverlay
                                                                                      : options_.overlay_topic,
                                                       topics::kOverlayQos);
  if (markers_period_ns_ > 0)
    markers_writer_ = std::make_unique<dds::RawWriter>(participant, &visualization_msgs_msg_dds__MarkerArray__desc,
                                                       options_.markers_topic.empty() ? topics::kMarkers
                                                                                      : options_.markers_topic,
                                                       topics::kMarkersQos);
  image_msg_.encoding = kRgb8;
  image_msg_.data._release = false;
}

VisualPublisher::~VisualPublisher() { stop(); }

void VisualPublisher::start() {
  if (enabled() && !thread_.joinable()) thread_ = std::thread([this] { loop(); });
}

void VisualPublisher::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::string VisualPublisher::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void VisualPublisher::offer(const camera::Frame& frame, const msg::GraspArray& grasps) {
  if (!thread_.joinable()) return;
  const int64_t now = dds::monotonic_ns();
  const bool overlay = overlay_writer_ && now >= next_overlay_ns_ && !frame.image.rgb.empty();
  const bool markers = markers_writer_ && now >= next_markers_ns_;
  const bool every_frame = bool(options_.sinks.grasps);
  if (!overlay && !markers && !every_frame) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || pending_) return;  // the visual thread is busy: this frame is not drawn
  if (overlay) {
    frame.image.rgb.copyTo(staged_.rgb);  // same size as last time: the buffer is reused
    next_overlay_ns_ = now + overlay_period_ns_;
  }
  if (markers) next_markers_ns_ = now + markers_period_ns_;
  staged_.grasps = grasps;  // vector and strings keep their capacity
  staged_.overlay = overlay;
  staged_.markers = markers;
  staged_.every_frame = every_frame;
  pending_ = true;
  lock.unlock();
  cv_.notify_one();
}

void VisualPublisher::loop() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) return;
      std::swap(staged_, working_);  // buffers trade places: nothing copied or allocated
      pending_ = false;
    }
    try {
      publish(working_);
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      if (error_ != e.what()) std::fprintf(stderr, "grconv-edge: warning: overlay/markers: %s\n", e.what());
      error_ = e.what();
    }
  }
}

void VisualPublisher::publish(Staged& s) {
  if (s.overlay) {
    render_overlay(s.rgb, s.grasps, options_.overlay, overlay_);
    sensor_msgs_msg_dds__Image_& m = image_msg_;
    m.header.stamp = {s.grasps.header.stamp.sec, s.grasps.header.stamp.nanosec};
    const size_t id_len = std::min(s.grasps.header.frame_id.size(), sizeof m.header.frame_id - 1);
    std::memcpy(m.header.frame_id, s.grasps.header.frame_id.data(), id_len);
    m.header.frame_id[id_len] = '\0';
    m.height = overlay_.height;
    m.width = overlay_.width;
    m.is_bigendian = 0;
    m.step = overlay_.width * 3;
    m.data._buffer = overlay_.rgb.data();
    m.data._length = m.data._maximum = uint32_t(overlay_.rgb.size());
    overlay_writer_->write(&m);
    if (options_.sinks.overlay) options_.sinks.overlay(m);
    overlays_.fetch_add(1);
  }
  if (s.markers) {
    const visualization_msgs_msg_dds__MarkerArray_& m = marker_builder_.build(s.grasps);
    markers_writer_->write(&m);
    if (options_.sinks.markers) options_.sinks.markers(m);
    markers_.fetch_add(1);
  }
  if (s.every_frame) {
    grconv_msgs_msg_dds__GraspArray_ c{};
    msg::Traits<msg::GraspArray>::encode(s.grasps, c, grasps_scratch_);
    options_.sinks.grasps(c);
  }
}

}  // namespace grconv::edge
