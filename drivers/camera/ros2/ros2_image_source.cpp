#include "drivers/camera/ros2/ros2_image_source.hpp"

#include <algorithm>

#include "model/base/error.hpp"

namespace grconv::camera {
namespace {

// ROS 2's sensor-data profile (best effort, volatile), but keep-last 1 on the images: the reader's history is
// the memory bound on what a peer's images cost, and the pairing would drop an older frame anyway.
constexpr dds::QosSpec kSensorDataQos{dds::Reliability::best_effort, dds::Durability::volatile_, 1};

std::string dds_topic(const std::string& ros_topic) {
  return "rt" + (ros_topic.starts_with('/') ? ros_topic : "/" + ros_topic);
}

}  // namespace

ImageView view(const CameraImage& m) {
  ImageView v;
  v.stamp_ns = int64_t{m.header.stamp.sec} * 1'000'000'000 + m.header.stamp.nanosec;
  v.frame_id = m.header.frame_id ? std::string_view(m.header.frame_id) : std::string_view();
  v.received_ns = dds::wall_time_ns();
  v.width = m.width;
  v.height = m.height;
  v.step = m.step;
  v.encoding = m.encoding ? std::string_view(m.encoding) : std::string_view();
  v.big_endian = m.is_bigendian != 0;
  v.data = m.data._buffer;
  v.size = m.data._length;
  return v;
}

namespace {

// The sample's buffers go back to the heap after an image over the limit, rather than stay the size of it for
// every later frame.
void release_if_oversize(CameraImage& m) {
  if (m.data._maximum <= kMaxImageBytes) return;
  dds_sample_free(&m, ros_image_type(), DDS_FREE_CONTENTS);
  m = {};
}

}  // namespace

CameraInfoView view(const CameraInfoSample& m) {
  CameraInfoView v;
  v.width = m.width;
  v.height = m.height;
  v.distortion_model = m.distortion_model ? std::string_view(m.distortion_model) : std::string_view();
  v.d = m.d._buffer;
  v.d_count = m.d._length;
  v.k = m.k;
  v.binning_x = m.binning_x;
  v.binning_y = m.binning_y;
  v.roi_x = m.roi.x_offset;
  v.roi_y = m.roi.y_offset;
  v.roi_width = m.roi.width;
  v.roi_height = m.roi.height;
  return v;
}

Ros2ImageSource::Ros2ImageSource(const std::string& arg, const SourceOptions& options)
    : PairingSource(options),
      topics_(parse_image_topics(arg)),
      participant_(options.dds_domain >= 0 ? uint32_t(options.dds_domain) : dds::default_domain()),
      colour_reader_(participant_, ros_image_type(), dds_topic(topics_.colour), kSensorDataQos),
      depth_reader_(participant_, ros_image_type(), dds_topic(topics_.depth), kSensorDataQos),
      info_reader_(participant_, ros_camera_info_type(), dds_topic(topics_.camera_info), kSensorDataQos) {
  const dds_entity_t ws = dds_create_waitset(participant_.get());
  dds::check(ws, "dds_create_waitset(" + topics_.colour + ")");
  waitset_ = dds::Entity(ws);
  for (const dds::RawReader* r : {&colour_reader_, &depth_reader_, &info_reader_})
    dds::check(dds_waitset_attach(ws, r->read_condition(), 0), "dds_waitset_attach", r->topic());
  dds::check(dds_waitset_attach(ws, ws, 0), "dds_waitset_attach", "trigger");  // stop() wakes it
  options_.log(describe());
}

Ros2ImageSource::~Ros2ImageSource() {
  dds_sample_free(&colour_msg_, ros_image_type(), DDS_FREE_CONTENTS);
  dds_sample_free(&depth_msg_, ros_image_type(), DDS_FREE_CONTENTS);
  dds_sample_free(&info_msg_, ros_camera_info_type(), DDS_FREE_CONTENTS);
}

std::string Ros2ImageSource::describe() const {
  return "ros2 camera topics " + topics_.colour + " + " + topics_.depth + " + " + topics_.camera_info +
         " (DDS domain " + std::to_string(participant_.domain()) + ", best effort)";
}

void Ros2ImageSource::stop() {
  stopping_ = true;
  FrameSource::stop();
  dds_waitset_set_trigger(waitset_.get(), true);
}

// Takes colour and depth alternately so that a backlog of both pairs up in order; stops at the first pair, and
// when stop() was called (a flood of samples that never pair must not hold the node).
bool Ros2ImageSource::drain() {
  while (!stopping_) {
    bool took = false;
    if (info_reader_.take_into(&info_msg_)) {
      pairer_.on_camera_info(view(info_msg_));
      took = true;
    }
    if (colour_reader_.take_into(&colour_msg_)) {
      pairer_.on_colour(view(colour_msg_));
      release_if_oversize(colour_msg_);
      took = true;
      account();
      if (pairer_.pair_ready()) return true;
    }
    if (depth_reader_.take_into(&depth_msg_)) {
      pairer_.on_depth(view(depth_msg_));
      release_if_oversize(depth_msg_);
      took = true;
      account();
      if (pairer_.pair_ready()) return true;
    }
    if (!took) return false;
  }
  return false;
}

bool Ros2ImageSource::next(Frame& frame) {
  for (;;) {
    if (limit_reached() || stopping_) return false;
    if (drain() || (pairer_.pair_ready() && !stopping_)) {
      deliver_pair(frame);
      return true;
    }
    dds::check(dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(200)), "dds_waitset_wait", topics_.colour);
  }
}

void add_ros2_source_kind() {
  add_source_kind("ros2", [](const std::string& arg, const SourceOptions& options) -> std::unique_ptr<FrameSource> {
    return std::make_unique<Ros2ImageSource>(arg, options);
  });
}

}  // namespace grconv::camera
