#include "drivers/camera/ros1/ros1_image_source.hpp"

#include "drivers/ros1/ros1_image_topics.hpp"

namespace grconv::camera {

Ros1ImageSource::Ros1ImageSource(const std::string& arg, const SourceOptions& options)
    : PairingSource(options), topics_(parse_image_topics(arg)) {
  // The callbacks run on the capture thread, inside spin_once() in next(): the pairer needs no lock.
  ros1::ImageCallbacks callbacks;
  callbacks.colour = [this](const ImageView& v) {
    if (!pairer_.pair_ready()) pairer_.on_colour(v);
    account();
  };
  callbacks.depth = [this](const ImageView& v) {
    if (!pairer_.pair_ready()) pairer_.on_depth(v);
    account();
  };
  callbacks.camera_info = [this](const CameraInfoView& v) { pairer_.on_camera_info(v); };
  subscriber_ = std::make_unique<ros1::Ros1ImageSubscriber>(topics_.colour, topics_.depth, topics_.camera_info,
                                                            std::move(callbacks));
  options_.log(describe());
}

Ros1ImageSource::~Ros1ImageSource() = default;

std::string Ros1ImageSource::describe() const {
  return "ros1 camera topics " + topics_.colour + " + " + topics_.depth + " + " + topics_.camera_info;
}

void Ros1ImageSource::stop() {
  stopping_ = true;
  FrameSource::stop();
  subscriber_->wake();
}

bool Ros1ImageSource::next(Frame& frame) {
  for (;;) {
    if (limit_reached() || stopping_) return false;
    if (pairer_.pair_ready()) {
      deliver_pair(frame);
      return true;
    }
    subscriber_->spin_once(0.2);
  }
}

void add_ros1_source_kind() {
  add_source_kind("ros1", [](const std::string& arg, const SourceOptions& options) -> std::unique_ptr<FrameSource> {
    return std::make_unique<Ros1ImageSource>(arg, options);
  });
}

}  // namespace grconv::camera
