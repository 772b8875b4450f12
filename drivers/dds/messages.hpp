#pragma once
// C++ value types for every message in drivers/dds/idl, and typed writers/readers that convert to and
// from the idlc-generated C structs. Each value type has the fields of its C struct, in the same order
// (GRCONV_MIRRORS below checks the count at compile time; docs/guide.md "Adding a message field").
// Writing borrows the C++ number buffers and copies strings into the structs' bounded char arrays (the
// scratch arrays are reused, so a steady stream of same-sized messages allocates nothing); a string or
// sequence longer than its IDL bound (kMax* below) is refused with a grconv::Error naming the field.
// Reading decodes into the caller's message, reusing its capacity.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/dds/dds.hpp"
#include "drivers/dds/field_count.hpp"
#include "grconv_grasps.h"
#include "grconv_robot.h"

namespace grconv::msg {

// The IDL's bounds (drivers/dds/idl, docs/edge.md "Bounds"): strings in bytes without the NUL.
inline constexpr size_t kMaxFrameId = std_msgs_msg_Header_Constants_MAX_FRAME_ID;
inline constexpr size_t kMaxGrasps = grconv_msgs_msg_GraspArray_Constants_MAX_GRASPS;
inline constexpr size_t kMaxCommandJoints = grconv_msgs_msg_JointCommand_Constants_MAX_JOINTS;
inline constexpr size_t kMaxStateJoints = grconv_msgs_msg_JointState_Constants_MAX_JOINTS;
inline constexpr size_t kMaxJointName = grconv_msgs_msg_JointState_Constants_MAX_JOINT_NAME;
inline constexpr size_t kMaxGripperName = grconv_msgs_msg_GripperCommand_Constants_MAX_GRIPPER_NAME;
inline constexpr size_t kMaxStatusMessage = grconv_msgs_msg_EdgeStatus_Constants_MAX_MESSAGE;
static_assert(grconv_msgs_msg_JointCommand_Constants_MAX_JOINT_NAME == kMaxJointName,
              "JointCommand and JointState share the joint-name scratch");

struct Time {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  static Time from_ns(int64_t ns);
  int64_t to_ns() const { return int64_t{sec} * 1'000'000'000 + nanosec; }
};

struct Header {
  Time stamp;
  std::string frame_id;
};

struct StageLatency {
  float queue_ms = 0, preprocess_ms = 0, network_ms = 0, decode_ms = 0, deproject_ms = 0, total_ms = 0;
};

struct Grasp {
  float u = 0, v = 0, angle = 0, width_px = 0, jaw_px = 0, quality = 0;
  float x = 0, y = 0, z = 0, width_m = 0;
  bool depth_valid = false;
};

struct GraspArray {
  Header header;
  uint64_t frame_number = 0;
  std::string camera_id, source_frame;
  uint32_t image_width = 0, image_height = 0;
  int32_t roi_x = 0, roi_y = 0, roi_width = 0, roi_height = 0;
  StageLatency latency;
  std::vector<Grasp> grasps;
};

struct EdgeStatus {
  Header header;
  std::string camera_id, source, state, message, model_hash, model, isa;
  uint32_t threads = 0;
  float camera_rate_hz = 0, publish_rate_hz = 0;
  uint64_t frames_captured = 0, frames_published = 0, frames_dropped = 0, frames_corrupt = 0, frames_failed = 0;
  uint32_t window_frames = 0;
  StageLatency p50, p90, p99, max;
  double uptime_s = 0;
};

struct JointCommand {
  enum Mode : int32_t {
    position = grconv_msgs_msg_JointCommand_Constants_POSITION_MODE,
    velocity = grconv_msgs_msg_JointCommand_Constants_VELOCITY_MODE,
    torque = grconv_msgs_msg_JointCommand_Constants_TORQUE_MODE,
    raw_position = grconv_msgs_msg_JointCommand_Constants_RAW_POSITION_MODE,
  };
  int32_t mode = position;
  std::vector<double> command;
  std::vector<std::string> names;
};

struct JointState {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

struct GripperCommand {
  enum Command : int32_t {
    go = grconv_msgs_msg_GripperCommand_Constants_GO,
    stop = grconv_msgs_msg_GripperCommand_Constants_STOP,
    calibrate = grconv_msgs_msg_GripperCommand_Constants_CALIBRATE,
  };
  Header header;
  std::string gripper;
  int32_t command = go;
  double position = 100, force = 100;  // Baxter scale: 0 closed ... 100 open; % of maximum force
  uint32_t command_id = 0;
};

struct GripperState {
  Header header;
  std::string gripper;
  bool enabled = false, calibrated = false, ready = false, moving = false, gripping = false, missed = false,
       error = false;
  double position = 0, force = 0;
  uint32_t command_id = 0;
};

// A field added to an IDL struct and not to its value type above (or the reverse) fails here.
#define GRCONV_MIRRORS(MSG, CTYPE)                          \
  static_assert(field_count<MSG>() == field_count<CTYPE>(), \
                "msg::" #MSG " and " #CTYPE " (drivers/dds/idl) differ in fields: add the field to both")
GRCONV_MIRRORS(Time, builtin_interfaces_msg_dds__Time_);
GRCONV_MIRRORS(Header, std_msgs_msg_dds__Header_);
GRCONV_MIRRORS(StageLatency, grconv_msgs_msg_dds__StageLatency_);
GRCONV_MIRRORS(Grasp, grconv_msgs_msg_dds__Grasp_);
GRCONV_MIRRORS(GraspArray, grconv_msgs_msg_dds__GraspArray_);
GRCONV_MIRRORS(EdgeStatus, grconv_msgs_msg_dds__EdgeStatus_);
GRCONV_MIRRORS(JointCommand, grconv_msgs_msg_dds__JointCommand_);
GRCONV_MIRRORS(JointState, grconv_msgs_msg_dds__JointState_);
GRCONV_MIRRORS(GripperCommand, grconv_msgs_msg_dds__GripperCommand_);
GRCONV_MIRRORS(GripperState, grconv_msgs_msg_dds__GripperState_);
#undef GRCONV_MIRRORS

// Per message: the generated C type, its descriptor, and the conversions. Scratch holds the pointer
// arrays a C view needs (strings of a sequence, nested structs) so encoding can reuse them.
template <class Msg>
struct Traits;

#define GRCONV_DDS_TRAITS(MSG, CTYPE, SCRATCH)                                  \
  template <>                                                                   \
  struct Traits<MSG> {                                                          \
    using CType = CTYPE;                                                        \
    using Scratch = SCRATCH;                                                    \
    static const dds_topic_descriptor_t* descriptor() { return &CTYPE##_desc; } \
    static void encode(const MSG& m, CType& c, Scratch& s);                     \
    static void decode(const CType& c, MSG& m);                                 \
  }

struct NoScratch {};
struct GraspArrayScratch {
  std::vector<grconv_msgs_msg_dds__Grasp_> grasps;
};
struct NamesScratch {
  std::vector<char> names;  // one (kMaxJointName + 1)-byte slot per name: the C sequence's element type
};

GRCONV_DDS_TRAITS(GraspArray, grconv_msgs_msg_dds__GraspArray_, GraspArrayScratch);
GRCONV_DDS_TRAITS(EdgeStatus, grconv_msgs_msg_dds__EdgeStatus_, NoScratch);
GRCONV_DDS_TRAITS(JointCommand, grconv_msgs_msg_dds__JointCommand_, NamesScratch);
GRCONV_DDS_TRAITS(JointState, grconv_msgs_msg_dds__JointState_, NamesScratch);
GRCONV_DDS_TRAITS(GripperCommand, grconv_msgs_msg_dds__GripperCommand_, NoScratch);
GRCONV_DDS_TRAITS(GripperState, grconv_msgs_msg_dds__GripperState_, NoScratch);
#undef GRCONV_DDS_TRAITS

}  // namespace grconv::msg

namespace grconv::dds {

template <class Msg>
class Writer {
 public:
  using Traits = msg::Traits<Msg>;
  Writer(const Participant& participant, const std::string& topic, const QosSpec& qos)
      : raw_(participant, Traits::descriptor(), topic, qos) {}

  void write(const Msg& m) {
    typename Traits::CType c{};
    Traits::encode(m, c, scratch_);
    raw_.write(&c);
  }
  void write(const Msg& m, int64_t source_timestamp_ns) {
    typename Traits::CType c{};
    Traits::encode(m, c, scratch_);
    raw_.write(&c, source_timestamp_ns);
  }
  uint32_t matched_readers() const { return raw_.matched_readers(); }
  bool wait_for_readers(uint32_t count, std::chrono::milliseconds timeout) const {
    return raw_.wait_for_readers(count, timeout);
  }
  bool wait_for_acks(std::chrono::milliseconds timeout) const { return raw_.wait_for_acks(timeout); }
  const std::string& topic() const { return raw_.topic(); }

 private:
  RawWriter raw_;
  typename Traits::Scratch scratch_;
};

template <class Msg>
class Reader {
 public:
  using Traits = msg::Traits<Msg>;
  Reader(const Participant& participant, const std::string& topic, const QosSpec& qos)
      : raw_(participant, Traits::descriptor(), topic, qos) {}

  // Takes the next sample if one is there (no waiting).
  bool try_take(Msg& out, SampleInfo* info = nullptr) {
    return raw_.take_one([&](const void* sample, const SampleInfo& si) {
      Traits::decode(*static_cast<const typename Traits::CType*>(sample), out);
      if (info) *info = si;
    });
  }
  // Waits up to `timeout` for a sample; false when none arrived.
  bool take(Msg& out, std::chrono::nanoseconds timeout, SampleInfo* info = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (try_take(out, info)) return true;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      raw_.wait(left);
    }
  }
  uint32_t matched_writers() const { return raw_.matched_writers(); }
  bool wait_for_writers(uint32_t count, std::chrono::milliseconds timeout) const {
    return raw_.wait_for_writers(count, timeout);
  }
  const std::string& topic() const { return raw_.topic(); }
  dds_entity_t entity() const { return raw_.entity(); }

 private:
  RawReader raw_;
};

}  // namespace grconv::dds
