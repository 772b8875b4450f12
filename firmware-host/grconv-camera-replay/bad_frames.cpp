#include "grconv-camera-replay/bad_frames.hpp"

#include <limits>

#include "drivers/camera/views/image_views.hpp"
#include "model/base/error.hpp"

namespace grconv::replay {

BadCase parse_bad_case(const std::string& t) {
  if (t == "long-frame-id") return BadCase::long_frame_id;
  if (t == "control-frame-id") return BadCase::control_frame_id;
  if (t == "future-stamp") return BadCase::future_stamp;
  if (t == "stamp-beyond-int32") return BadCase::stamp_beyond_int32;
  if (t == "clock-restart") return BadCase::clock_restart;
  if (t == "inf-depth") return BadCase::inf_depth;
  if (t == "empty-image") return BadCase::empty_image;
  if (t == "oversize-image") return BadCase::oversize_image;
  throw Error("--bad '" + t + "': expected one of " + bad_case_names());
}

const char* bad_case_names() {
  return "long-frame-id, control-frame-id, future-stamp, stamp-beyond-int32 (ros1), clock-restart, inf-depth, "
         "empty-image, oversize-image";
}

int64_t BadFrames::stamp(uint64_t frame, int64_t now_ns) {
  constexpr int64_t kSecond = 1'000'000'000;
  if (bad == BadCase::clock_restart) {
    if (int64_t(frame) == at) clock_restart_offset_ns = now_ns - kSecond;
    return now_ns - clock_restart_offset_ns;
  }
  if (!applies(frame)) return now_ns;
  if (bad == BadCase::future_stamp) return now_ns + 1'000'000 * kSecond;
  if (bad == BadCase::stamp_beyond_int32) return 4'000'000'000 * kSecond + now_ns % kSecond;
  return now_ns;
}

std::string BadFrames::frame_id(uint64_t frame, const std::string& normal, bool ros1) const {
  if (!applies(frame)) return normal;
  if (bad == BadCase::long_frame_id) return std::string(200, 'f');
  if (bad == BadCase::control_frame_id) return normal + (ros1 ? std::string(1, '\0') : std::string(1, '\x01')) + "x";
  return normal;
}

void BadFrames::patch_depth(uint64_t frame, cv::Mat& metres) const {
  if (!applies(frame) || bad != BadCase::inf_depth || metres.empty()) return;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // A band of rows too far and a patch too close, both inside the centre crop the network sees: where a 16UC1
  // camera would send 0.
  const int w = metres.cols, h = metres.rows;
  metres(cv::Rect(0, h * 3 / 10, w, h / 10)).setTo(kInf);
  metres(cv::Rect(w * 35 / 100, h / 2, w / 10, h / 10)).setTo(-kInf);
}

const std::vector<uint8_t>& BadFrames::colour_bytes(uint64_t frame, const std::vector<uint8_t>& bytes) {
  if (!applies(frame)) return bytes;
  if (bad == BadCase::empty_image) {
    crafted_.clear();
    return crafted_;
  }
  if (bad == BadCase::oversize_image) {
    crafted_.assign(camera::kMaxImageBytes + 1024, 0x55);
    return crafted_;
  }
  return bytes;
}

}  // namespace grconv::replay
