#include "drivers/ros1/ros1_image_topics.hpp"

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <string>
#include <vector>

#include "drivers/ros1/baxter_topics.hpp"
#include "drivers/ros1/ros1_image_views.hpp"
#include "model/base/error.hpp"

namespace grconv::ros1 {
namespace {

void require_master(const char* who) {
  if (!ros::master::check())
    throw Error(std::string(who) + ": no ROS master answers at " + ros::master::getURI() +
                " (set ROS_MASTER_URI, and ROS_IP to this machine's address on the camera's network)");
}

}  // namespace

camera::ImageView view(const BoundedImage& m) {
  camera::ImageView v;
  v.stamp_ns = int64_t(m.stamp.toNSec());  // uint32 seconds fit int64 ns; the pairer range-checks them
  v.frame_id = m.frame_id;
  v.width = m.width;
  v.height = m.height;
  v.step = m.step;
  v.encoding = m.encoding;
  v.big_endian = m.is_bigendian != 0;
  v.data = m.data.empty() ? nullptr : m.data.data();
  v.size = m.declared_bytes;  // with no data when it was over the limit
  return v;
}

camera::CameraInfoView view(const sensor_msgs::CameraInfo& m) {
  camera::CameraInfoView v;
  v.width = m.width;
  v.height = m.height;
  v.distortion_model = m.distortion_model;
  v.d = m.D.data();
  v.d_count = m.D.size();
  v.k = m.K.data();
  v.binning_x = m.binning_x;
  v.binning_y = m.binning_y;
  v.roi_x = m.roi.x_offset;
  v.roi_y = m.roi.y_offset;
  v.roi_width = m.roi.width;
  v.roi_height = m.roi.height;
  return v;
}

struct Ros1ImageSubscriber::Impl {
  ImageCallbacks callbacks;
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> node;
  ros::Subscriber colour, depth, info;

  void on_colour(const boost::shared_ptr<const BoundedImage>& m) { callbacks.colour(view(*m)); }
  void on_depth(const boost::shared_ptr<const BoundedImage>& m) { callbacks.depth(view(*m)); }
  void on_info(const sensor_msgs::CameraInfo::ConstPtr& m) { callbacks.camera_info(view(*m)); }
};

Ros1ImageSubscriber::Ros1ImageSubscriber(const std::string& colour_topic, const std::string& depth_topic,
                                         const std::string& camera_info_topic, ImageCallbacks callbacks)
    : impl_(std::make_unique<Impl>()) {
  init_node("grconv_edge");
  require_master("ros1 camera source");
  Impl& m = *impl_;
  m.callbacks = std::move(callbacks);
  m.node = std::make_unique<ros::NodeHandle>();
  m.node->setCallbackQueue(&m.queue);
  // Camera drivers publish over TCPROS; no Nagle delay on the frames. One image queued per topic: roscpp holds
  // each message whole (up to its own bound of 1 GB) until its callback, so the queue is the memory bound, and
  // the pairing would drop an older frame anyway.
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  m.colour = m.node->subscribe(colour_topic, kImageQueue, &Impl::on_colour, &m, hints);
  m.depth = m.node->subscribe(depth_topic, kImageQueue, &Impl::on_depth, &m, hints);
  m.info = m.node->subscribe(camera_info_topic, 5, &Impl::on_info, &m, hints);
}

Ros1ImageSubscriber::~Ros1ImageSubscriber() {
  impl_->colour.shutdown();
  impl_->depth.shutdown();
  impl_->info.shutdown();
}

void Ros1ImageSubscriber::spin_once(double timeout_s) { impl_->queue.callOne(ros::WallDuration(timeout_s)); }

void Ros1ImageSubscriber::wake() {
  // An empty callback ends a blocked callOne().
  struct Nothing : ros::CallbackInterface {
    CallResult call() override { return Success; }
  };
  impl_->queue.addCallback(boost::make_shared<Nothing>());
}

struct Ros1ImagePublisher::Impl {
  std::unique_ptr<ros::NodeHandle> node;
  ros::Publisher colour, depth, info;
  sensor_msgs::Image colour_msg, depth_msg;
  sensor_msgs::CameraInfo info_msg;
};

Ros1ImagePublisher::Ros1ImagePublisher(const std::string& colour_topic, const std::string& depth_topic,
                                       const std::string& camera_info_topic)
    : impl_(std::make_unique<Impl>()) {
  init_node("grconv_camera_replay");
  require_master("grconv-camera-replay");
  Impl& m = *impl_;
  m.node = std::make_unique<ros::NodeHandle>();
  m.colour = m.node->advertise<sensor_msgs::Image>(colour_topic, 5);
  m.depth = m.node->advertise<sensor_msgs::Image>(depth_topic, 5);
  m.info = m.node->advertise<sensor_msgs::CameraInfo>(camera_info_topic, 5);
}

Ros1ImagePublisher::~Ros1ImagePublisher() = default;

uint32_t Ros1ImagePublisher::subscribers() const {
  return std::min(
      {impl_->colour.getNumSubscribers(), impl_->depth.getNumSubscribers(), impl_->info.getNumSubscribers()});
}

void Ros1ImagePublisher::publish(const camera::ImageView& colour, const camera::ImageView& depth,
                                 const CameraInfoOut& info) {
  Impl& m = *impl_;
  auto fill = [](sensor_msgs::Image& out, const camera::ImageView& v) {
    out.header.stamp.fromNSec(uint64_t(v.stamp_ns));
    out.header.frame_id.assign(v.frame_id.data(), v.frame_id.size());
    out.width = v.width;
    out.height = v.height;
    out.step = v.step;
    out.encoding.assign(v.encoding.data(), v.encoding.size());
    out.is_bigendian = v.big_endian;
    out.data.assign(v.data, v.data + v.size);
  };
  fill(m.colour_msg, colour);
  fill(m.depth_msg, depth);
  sensor_msgs::CameraInfo& i = m.info_msg;
  i.header = m.colour_msg.header;
  i.width = info.width;
  i.height = info.height;
  i.distortion_model = "plumb_bob";
  i.D.assign(info.d, info.d + 5);
  std::copy(info.k, info.k + 9, i.K.begin());
  i.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  i.P = {info.k[0], 0, info.k[2], 0, 0, info.k[4], info.k[5], 0, 0, 0, 1, 0};
  m.info.publish(i);
  m.colour.publish(m.colour_msg);
  m.depth.publish(m.depth_msg);
}

}  // namespace grconv::ros1
