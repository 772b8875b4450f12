#pragma once
// Where joint position set-points go: a small lifecycle in the manner of ros2_control's hardware
// interfaces. configure() resolves the joint names once (the control loop never handles a string);
// activate() opens the channel; write() sends one set-point per configured joint, in configure()'s order,
// stamped with the caller's time; deactivate() stops sending. The DDS sink below publishes Baxter's
// JointCommand; a SocketCAN/CiA 402 sink can sit behind the same interface.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace grconv::robot {

class JointCommandSink {
 public:
  virtual ~JointCommandSink() = default;
  // Throws grconv::Error for an empty or duplicated name list, or names the sink cannot drive.
  virtual void configure(std::span<const std::string> joint_names) = 0;
  virtual void activate() = 0;
  // positions.size() must equal the configured joint count; t_ns is CLOCK_REALTIME (ns). Throws
  // grconv::Error when not active, on a size mismatch or a non-finite value (nothing is sent then).
  virtual void write(std::span<const double> positions, int64_t t_ns) = 0;
  virtual void deactivate() = 0;
  virtual const char* name() const = 0;
};

// Shared argument checks for implementations.
void check_joint_names(std::span<const std::string> names);
void check_positions(std::span<const double> positions, size_t expected, const char* sink);

}  // namespace grconv::robot
