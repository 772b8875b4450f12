#include "drivers/camera/image_topics.hpp"

#include <algorithm>
#include <cmath>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "drivers/clock/clock.hpp"
#include "model/base/error.hpp"

namespace grconv::camera {
namespace {

std::string size_text(uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); }

// Rows of `bytes_per_row` bytes at `step` apart must lie inside the message.
std::string layout_problem(const ImageView& m, size_t bytes_per_pixel) {
  if (m.size > kMaxImageBytes || (m.size > 0 && !m.data))
    return "image of " + std::to_string(m.size) + " bytes is larger than the limit of " +
           std::to_string(kMaxImageBytes);
  if (m.width == 0 || m.height == 0) return "empty image (" + size_text(m.width, m.height) + ")";
  if (m.width > 16384 || m.height > 16384) return "image " + size_text(m.width, m.height) + " is too large";
  const size_t row = size_t(m.width) * bytes_per_pixel;
  if (m.step < row)
    return "step " + std::to_string(m.step) + " is shorter than a row of " + std::to_string(row) + " bytes";
  if (m.size < size_t(m.step) * (m.height - 1) + row)
    return "data has " + std::to_string(m.size) + " bytes, " + size_text(m.width, m.height) + " at step " +
           std::to_string(m.step) + " needs " + std::to_string(size_t(m.step) * m.height);
  if (m.big_endian && bytes_per_pixel > 1 && m.encoding != "rgb8" && m.encoding != "bgr8" && m.encoding != "rgba8")
    return "big-endian " + std::string(m.encoding) + " is not supported";
  return "";
}

}  // namespace

std::string frame_id_problem(std::string_view id) {
  if (id.size() > kMaxFrameIdBytes)
    return "frame_id of " + std::to_string(id.size()) + " bytes, more than " + std::to_string(kMaxFrameIdBytes);
  for (size_t i = 0; i < id.size(); ++i) {
    const auto c = uint8_t(id[i]);
    if (c < 0x20 || c > 0x7e) {
      static const char* const hex = "0123456789abcdef";
      return std::string("frame_id has byte 0x") + hex[c >> 4] + hex[c & 15] + " at " + std::to_string(i) +
             " (printable ASCII only)";
    }
  }
  return "";
}

std::string stamp_problem(int64_t stamp_ns) {
  if (stamp_ns < 0) return "stamp before 1970";
  if (stamp_ns / 1'000'000'000 > INT32_MAX)
    return "stamp of " + std::to_string(stamp_ns / 1'000'000'000) + " s does not fit int32 seconds";
  return "";
}

ImageTopics default_image_topics(const std::string& ns) {
  size_t b = 0, e = ns.size();
  while (b < e && ns[b] == '/') ++b;
  while (e > b && ns[e - 1] == '/') --e;
  std::string prefix;
  if (b < e) prefix.append("/").append(ns, b, e - b);
  return {prefix + "/color/image_raw", prefix + "/aligned_depth_to_color/image_raw", prefix + "/color/camera_info"};
}

ImageTopics parse_image_topics(const std::string& arg) {
  const size_t comma = arg.find(',');
  ImageTopics topics = default_image_topics(arg.substr(0, comma));
  size_t at = comma;
  while (at != std::string::npos) {
    const size_t end = arg.find(',', at + 1);
    const std::string item = arg.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (value.empty()) throw Error("camera topics option '" + item + "': expected color=, depth= or info=TOPIC");
    if (key == "color" || key == "colour") {
      topics.colour = value;
    } else if (key == "depth") {
      topics.depth = value;
    } else if (key == "info" || key == "camera_info") {
      topics.camera_info = value;
    } else {
      throw Error("camera topics option '" + key + "': expected color, depth or info");
    }
    at = end;
  }
  return topics;
}

std::string decode_colour_image(const ImageView& m, cv::Mat& rgb) {
  size_t channels = 0;
  bool swap = false;
  if (m.encoding == "rgb8") {
    channels = 3;
  } else if (m.encoding == "bgr8") {
    channels = 3;
    swap = true;
  } else if (m.encoding == "rgba8") {
    channels = 4;
  } else {
    return "colour encoding '" + std::string(m.encoding) + "' is not supported (rgb8, bgr8 or rgba8)";
  }
  if (std::string why = layout_problem(m, channels); !why.empty()) return why;
  rgb.create(int(m.height), int(m.width), CV_8UC3);
  for (uint32_t r = 0; r < m.height; ++r) {
    const uint8_t* in = m.data + size_t(r) * m.step;
    uint8_t* out = rgb.ptr<uint8_t>(int(r));
    if (channels == 3 && !swap) {
      std::memcpy(out, in, size_t(m.width) * 3);
    } else {
      for (uint32_t c = 0; c < m.width; ++c, in += channels, out += 3) {
        out[0] = swap ? in[2] : in[0];
        out[1] = in[1];
        out[2] = swap ? in[0] : in[2];
      }
    }
  }
  return "";
}

std::string decode_depth_image(const ImageView& m, cv::Mat& depth) {
  const bool millimetres = m.encoding == "16UC1" || m.encoding == "mono16";
  if (!millimetres && m.encoding != "32FC1")
    return "depth encoding '" + std::string(m.encoding) + "' is not supported (16UC1 millimetres or 32FC1 metres)";
  if (std::string why = layout_problem(m, millimetres ? 2 : 4); !why.empty()) return why;
  depth.create(int(m.height), int(m.width), CV_32FC1);
  for (uint32_t r = 0; r < m.height; ++r) {
    const uint8_t* in = m.data + size_t(r) * m.step;
    float* out = depth.ptr<float>(int(r));
    if (millimetres) {
      for (uint32_t c = 0; c < m.width; ++c) {
        uint16_t mm;
        std::memcpy(&mm, in + 2 * c, 2);  // rows need not be aligned
        out[c] = float(mm) * 0.001f;
      }
    } else {
      for (uint32_t c = 0; c < m.width; ++c) {
        float metres;
        std::memcpy(&metres, in + 4 * c, 4);
        out[c] = std::isfinite(metres) ? metres : 0.f;  // REP 117's ±Inf and NaN: no depth, as 16UC1's 0
      }
    }
  }
  return "";
}

std::string intrinsics_from_camera_info(const CameraInfoView& m, calib::CameraIntrinsics& out) {
  if (m.width == 0 || m.height == 0) return "camera_info has no image size";
  if (!m.k) return "camera_info has no K";
  if (m.binning_x > 1 || m.binning_y > 1)
    return "camera_info binning " + std::to_string(m.binning_x) + "x" + std::to_string(m.binning_y) +
           " is not supported";
  const bool roi_full = (m.roi_width == 0 && m.roi_height == 0) ||
                        (m.roi_x == 0 && m.roi_y == 0 && m.roi_width == m.width && m.roi_height == m.height);
  if (!roi_full) return "camera_info region of interest is not supported";
  const std::string model(m.distortion_model);
  // Terms beyond OpenCV's five must be zero: the deprojection knows k1 k2 p1 p2 k3 only.
  size_t known = 5;
  if (model == "plumb_bob" || model == "rational_polynomial") {
    known = 5;
  } else if (model == "equidistant") {
    known = 0;  // a fisheye model of its own: only without distortion
  } else if (!model.empty() && model != "none") {
    return "camera_info distortion model '" + model + "' is not supported (plumb_bob, rational_polynomial)";
  }
  for (size_t i = known; i < m.d_count; ++i)
    if (m.d[i] != 0)
      return "camera_info distortion model '" + model + "' with D[" + std::to_string(i) +
             "] != 0 is not supported (only k1 k2 p1 p2 k3)";
  calib::CameraIntrinsics k;
  k.width = int(m.width);
  k.height = int(m.height);
  k.fx = m.k[0];
  k.cx = m.k[2];
  k.fy = m.k[4];
  k.cy = m.k[5];
  for (size_t i = 0; i < std::min(known, m.d_count); ++i) k.distortion[i] = m.d[i];
  try {
    k.validate();
  } catch (const Error& e) {
    return std::string("camera_info: ") + e.what();
  }
  out = k;
  return "";
}

RgbdPairer::RgbdPairer(double rate_hz, CropMode crop, int crop_size)
    : rate_hz_(rate_hz), crop_(crop), crop_size_(crop_size) {
  if (!(rate_hz > 0)) throw Error("camera rate must be positive");
}

int64_t RgbdPairer::period_ns() const {
  if (gap_count_ == 0) return int64_t(1e9 / rate_hz_);
  return *std::min_element(gaps_, gaps_ + gap_count_);
}

int64_t RgbdPairer::tolerance_ns() const { return period_ns() / 2; }

void RgbdPairer::note_colour_stamp(int64_t stamp_ns) {
  if (last_colour_ns_ != INT64_MIN) {
    gaps_[gap_next_] = stamp_ns - last_colour_ns_;
    gap_next_ = (gap_next_ + 1) % kPeriodWindow;
    gap_count_ = std::min(gap_count_ + 1, kPeriodWindow);
  }
  last_colour_ns_ = stamp_ns;
}

void RgbdPairer::problem(const char* stream, int64_t stamp_ns, std::string_view why) {
  last_problem_.assign(stream);
  last_problem_ += " ";
  last_problem_ += std::to_string(stamp_ns / 1'000'000'000) + "." + std::to_string(stamp_ns % 1'000'000'000);
  last_problem_ += ": ";
  last_problem_ += why;
}

void RgbdPairer::drop_unpaired(const char* stream, Pending& p, std::string_view why) {
  ++counts_.unpaired;
  problem(stream, p.stamp_ns, why);
  p.present = false;
}

void RgbdPairer::on_camera_info(const CameraInfoView& info) {
  calib::CameraIntrinsics k;
  const std::string why = intrinsics_from_camera_info(info, k);
  if (why.empty()) {
    intrinsics_ = k;
    have_intrinsics_ = true;
    intrinsics_problem_.clear();
  } else if (why != intrinsics_problem_) {
    have_intrinsics_ = false;
    intrinsics_problem_ = why;
  }
}

void RgbdPairer::resynchronise() {
  ++resyncs_;
  if (colour_.present) drop_unpaired("colour", colour_, "unpaired (the camera's clock jumped): dropped");
  if (depth_.present) drop_unpaired("depth", depth_, "unpaired (the camera's clock jumped): dropped");
  last_colour_ns_ = last_depth_ns_ = last_pair_ns_ = INT64_MIN;
  gap_count_ = gap_next_ = 0;
  jumps_ = out_of_order_run_ = 0;
  have_offset_ = false;
}

bool RgbdPairer::admit(const char* stream, const ImageView& m, int64_t last_stream_ns) {
  std::string why = stamp_problem(m.stamp_ns);
  if (why.empty()) why = frame_id_problem(m.frame_id);
  if (!why.empty()) {
    ++counts_.rejected;
    problem(stream, m.stamp_ns, "rejected: " + why);
    return false;
  }
  const int64_t received = m.received_ns ? m.received_ns : clock::wall_ns();
  const int64_t offset = m.stamp_ns - received;
  if (have_offset_ && (offset - offset_ns_ > kClockJumpNs || offset_ns_ - offset > kClockJumpNs)) {
    if (jumps_ > 0 && std::abs(offset - jump_offset_ns_) <= kClockJumpNs) {
      ++jumps_;
    } else {
      jumps_ = 1;
      jump_offset_ns_ = offset;
    }
    if (jumps_ < kResyncAfter) {
      ++counts_.rejected;
      problem(stream, m.stamp_ns,
              "rejected: stamp " + std::string(offset > offset_ns_ ? "+" : "-") +
                  std::to_string(std::abs(offset - offset_ns_) / 1'000'000'000) +
                  " s off the camera's clock against ours (a clock jump; resynchronised after " +
                  std::to_string(kResyncAfter) + " in a row)");
      return false;
    }
    resynchronise();
  } else if (m.stamp_ns <= last_stream_ns || m.stamp_ns <= last_pair_ns_) {
    jumps_ = 0;
    if (++out_of_order_run_ < kResyncAfter) {
      ++counts_.out_of_order;
      problem(stream, m.stamp_ns,
              std::string("out of order (not newer than the last ") + stream + " frame or pair): dropped");
      return false;
    }
    resynchronise();
  }
  jumps_ = out_of_order_run_ = 0;
  have_offset_ = true;
  offset_ns_ = offset;
  return true;
}

void RgbdPairer::on_colour(const ImageView& m) {
  if (!admit("colour", m, last_colour_ns_)) return;
  std::string why = decode_colour_image(m, colour_scratch_);
  if (why.empty() && width_ && (colour_scratch_.cols != width_ || colour_scratch_.rows != height_))
    why = "size changed from " + size_text(uint32_t(width_), uint32_t(height_)) + " to " + size_text(m.width, m.height);
  if (!why.empty()) {
    ++counts_.rejected;
    problem("colour", m.stamp_ns, "rejected: " + why);
    return;
  }
  note_colour_stamp(m.stamp_ns);
  if (colour_.present) drop_unpaired("colour", colour_, "unpaired (no depth within half a frame period): dropped");
  cv::swap(colour_.image, colour_scratch_);
  colour_.stamp_ns = m.stamp_ns;
  colour_.frame_id.assign(m.frame_id);
  colour_.present = true;
  try_pair();
}

void RgbdPairer::on_depth(const ImageView& m) {
  if (!admit("depth", m, last_depth_ns_)) return;
  std::string why = decode_depth_image(m, depth_scratch_);
  if (why.empty() && width_ && (depth_scratch_.cols != width_ || depth_scratch_.rows != height_))
    why = "depth " + size_text(m.width, m.height) + " does not match colour " +
          size_text(uint32_t(width_), uint32_t(height_)) + " (is depth aligned to colour?)";
  if (!why.empty()) {
    ++counts_.rejected;
    problem("depth", m.stamp_ns, "rejected: " + why);
    return;
  }
  last_depth_ns_ = m.stamp_ns;
  if (depth_.present) drop_unpaired("depth", depth_, "unpaired (no colour within half a frame period): dropped");
  cv::swap(depth_.image, depth_scratch_);
  depth_.stamp_ns = m.stamp_ns;
  depth_.present = true;
  try_pair();
}

void RgbdPairer::try_pair() {
  if (!colour_.present || !depth_.present || pair_ready_) return;
  const int64_t tol = tolerance_ns();
  const int64_t dt = colour_.stamp_ns - depth_.stamp_ns;
  // Stamps only grow, so the older of two frames too far apart can never pair any more.
  if (dt > tol) return drop_unpaired("depth", depth_, "unpaired (no colour within half a frame period): dropped");
  if (dt < -tol) return drop_unpaired("colour", colour_, "unpaired (no depth within half a frame period): dropped");
  if (depth_.image.size() != colour_.image.size()) {  // only before the stream's size is known
    ++counts_.rejected;
    problem("depth", depth_.stamp_ns,
            "rejected: depth " + size_text(uint32_t(depth_.image.cols), uint32_t(depth_.image.rows)) +
                " does not match colour " + size_text(uint32_t(colour_.image.cols), uint32_t(colour_.image.rows)) +
                " (is depth aligned to colour?)");
    colour_.present = depth_.present = false;
    return;
  }
  std::string why = intrinsics_problem_;
  if (why.empty() && (intrinsics_.width != colour_.image.cols || intrinsics_.height != colour_.image.rows))
    why = "camera_info is for " + size_text(uint32_t(intrinsics_.width), uint32_t(intrinsics_.height)) +
          ", the images are " + size_text(uint32_t(colour_.image.cols), uint32_t(colour_.image.rows));
  if (why.empty() && crop_ == CropMode::full && colour_.image.cols != colour_.image.rows)
    why = "--crop full needs square images, these are " +
          size_text(uint32_t(colour_.image.cols), uint32_t(colour_.image.rows)) + " (use --crop centre)";
  if (why.empty() && (colour_.image.cols < crop_size_ || colour_.image.rows < crop_size_))
    why = "images " + size_text(uint32_t(colour_.image.cols), uint32_t(colour_.image.rows)) + " are smaller than the " +
          std::to_string(crop_size_) + " px crop";
  if (!why.empty()) {
    ++counts_.rejected;
    problem("pair", colour_.stamp_ns, "rejected: " + why);
    colour_.present = depth_.present = false;
    return;
  }
  pair_ready_ = true;
}

bool RgbdPairer::take_pair(Frame& frame) {
  if (!pair_ready_) return false;
  pair_ready_ = false;
  cv::swap(frame.image.rgb, colour_.image);
  cv::swap(frame.image.depth, depth_.image);
  colour_.present = depth_.present = false;
  last_pair_ns_ = std::max(colour_.stamp_ns, depth_.stamp_ns);
  width_ = frame.image.rgb.cols;
  height_ = frame.image.rgb.rows;
  frame.intrinsics = intrinsics_;
  frame.crop = choose_crop(crop_, false, height_, width_, crop_size_, std::nullopt);
  frame.frame_id.assign(colour_.frame_id);
  frame.capture_wall_ns = colour_.stamp_ns;
  frame.name.clear();
  return true;
}

}  // namespace grconv::camera
