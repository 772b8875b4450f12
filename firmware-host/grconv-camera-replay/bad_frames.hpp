#pragma once
// grconv-camera-replay --bad CASE --bad-at N: the bad camera messages a driver sends now and then, crafted into
// the stream at frame N (and the --bad-count - 1 frames after it), for the tests that the edge node rides
// through them. Every other frame is the folder's, unchanged.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grconv::replay {

enum class BadCase {
  none,
  long_frame_id,       // a 200-byte frame_id (a long TF prefix)
  control_frame_id,    // a frame_id with a control byte (ROS 1: a NUL; DDS strings end at one, so 0x01)
  future_stamp,        // stamped 10^6 s ahead of the clock (a device clock gone wrong)
  stamp_beyond_int32,  // ROS 1: sec = 4000000000 (valid uint32, beyond our int32 seconds)
  clock_restart,       // from this frame on the stamps restart at 1 s (a driver restarted on its device clock)
  inf_depth,           // 32FC1 depth with +Inf (too far) and -Inf (too close) patches, REP 117
  empty_image,         // a colour message with no data
  oversize_image,      // a colour message with more data than the edge node takes
};
BadCase parse_bad_case(const std::string& text);  // throws grconv::Error
const char* bad_case_names();                     // for --help

struct BadFrames {
  BadCase bad = BadCase::none;
  int64_t at = 3, count = 1;
  int64_t clock_restart_offset_ns = 0;  // clock_restart: subtracted from every later stamp

  bool applies(uint64_t frame) const {
    return bad != BadCase::none && int64_t(frame) >= at && int64_t(frame) < at + count;
  }
  // The stamp frame `frame` goes out with, `now_ns` being the clock's.
  int64_t stamp(uint64_t frame, int64_t now_ns);
  // The frame_id it goes out with (`ros1`: a NUL can travel).
  std::string frame_id(uint64_t frame, const std::string& normal, bool ros1) const;
  // REP 117 patches in 32FC1 metres (the frame's depth image, changed in place when the case applies).
  void patch_depth(uint64_t frame, cv::Mat& metres) const;
  // The colour bytes of an empty or oversize message (`bytes` otherwise).
  const std::vector<uint8_t>& colour_bytes(uint64_t frame, const std::vector<uint8_t>& bytes);

 private:
  std::vector<uint8_t> crafted_;
};

}  // namespace grconv::replay
