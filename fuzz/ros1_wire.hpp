#pragma once
// ROS 1 messages as they arrive over TCPROS, for the fuzz targets and their seeds, with no ROS type in this header
// (the targets are C++20, roscpp's headers C++17; fuzz/ros1_wire.cpp is the C++17 side): a message body as
// roscpp deserialises it, handed on as the view the camera subscriber gives the pairing; and our messages
// serialised as a publisher sends them.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivers/camera/views/image_views.hpp"

namespace grconv::fuzz {

// roscpp reads a sequence's length and allocates that many elements before it checks that the message holds
// them: a 100-byte message may claim 4 G elements. That is a transient allocation bounded by the subscriber's
// message-size limit, not a parse of ours, so the targets skip messages whose declared sequence lengths cannot
// fit in their bytes (checked here on the wire layout) and hand roscpp only the rest.
enum class Ros1Message { image, camera_info, joint_state, assembly_state, end_effector_state };
bool ros1_sequences_fit(Ros1Message type, const uint8_t* data, size_t size);

// Deserialises a sensor_msgs/Image (CameraInfo) body with roscpp and calls `use` with drivers/ros1's view of it,
// as Ros1ImageSubscriber does. False (and no call) when roscpp drops the message as not deserialisable.
bool ros1_image(const uint8_t* data, size_t size, const std::function<void(const camera::ImageView&)>& use);
bool ros1_camera_info(const uint8_t* data, size_t size, const std::function<void(const camera::CameraInfoView&)>& use);

// A sensor_msgs/JointState body's names and positions as roscpp deserialises them; false when it cannot.
bool ros1_joint_state(const uint8_t* data, size_t size, std::vector<std::string>& names,
                      std::vector<double>& positions);

// Serialised bodies, filled as Ros1ImagePublisher fills them (CameraInfo: plumb_bob, R identity, P = [K | 0]).
std::vector<uint8_t> ros1_serialize_image(const camera::ImageView& v);
std::vector<uint8_t> ros1_serialize_camera_info(int64_t stamp_ns, const std::string& frame_id, uint32_t width,
                                                uint32_t height, const double (&k)[9], const double (&d)[5]);
std::vector<uint8_t> ros1_serialize_joint_state(int64_t stamp_ns, const std::vector<std::string>& names,
                                                const std::vector<double>& positions);
struct Ros1AssemblyState {
  bool ready = false, enabled = false, stopped = false, error = false;
  uint8_t estop_button = 0, estop_source = 0;
};
std::vector<uint8_t> ros1_serialize_assembly_state(const Ros1AssemblyState& s);
struct Ros1GripperState {
  int64_t stamp_ns = 0;
  uint32_t id = 0;
  uint8_t enabled = 1, calibrated = 1, ready = 1, moving = 0, gripping = 0, missed = 0, error = 0, reverse = 0;
  float position = 100, force = 30;
  std::string state = "{}", command, command_sender;
  uint32_t command_sequence = 0;
};
std::vector<uint8_t> ros1_serialize_end_effector_state(const Ros1GripperState& s);

}  // namespace grconv::fuzz
