#pragma once
// What a receiver checks in a sample from another process before it uses any field. Cyclone has already
// dropped samples that break the IDL's bounds (sequence lengths, string lengths) or are malformed CDR; these
// checks cover what CDR cannot say: NaN and infinities, lengths that must agree, values out of their range,
// enumerations with unknown values. Each returns false with `why` set (naming the field) when the sample must
// be refused; a valid sample leaves `why` alone. No allocation unless a sample is refused, so the control loop
// may call them every period. docs/safety.md lists what each receiver does with a refusal.
#include <string>

#include "drivers/dds/messages.hpp"

namespace grconv::msg {

// header.stamp.nanosec in [0, 1e9).
bool valid(const Header& h, std::string* why);
// Each grasp: u, v, angle, width_px, jaw_px, quality finite; angle in [-pi/2, pi/2]; with depth_valid also
// x, y, z, width_m finite and z > 0 (without it those are not to be used). Widths are not sign-checked: the
// network's width head has no activation.
// At most kMaxGrasps grasps; latencies finite.
bool valid(const GraspArray& m, std::string* why);
// Names non-empty and unique, at most kMaxStateJoints; position has one value per name; velocity and effort
// one per name or none; every value finite.
bool valid(const JointState& m, std::string* why);
// position and force finite, in [0, 100] (Baxter's scale).
bool valid(const GripperState& m, std::string* why);
// A known mode; one finite command per name; names non-empty and unique, at most kMaxCommandJoints.
bool valid(const JointCommand& m, std::string* why);
// A known command; position and force finite, in [0, 100].
bool valid(const GripperCommand& m, std::string* why);
// A known state; rates and uptime finite and not negative; latencies finite.
bool valid(const EdgeStatus& m, std::string* why);

}  // namespace grconv::msg
