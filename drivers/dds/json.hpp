#pragma once
// JSON for every message (field names as in the IDL), for grconv-echo and tests. NaN becomes null.
#include <nlohmann/json.hpp>

#include "drivers/dds/messages.hpp"

namespace grconv::msg {

void to_json(nlohmann::json& j, const Time& t);
void to_json(nlohmann::json& j, const Header& h);
void to_json(nlohmann::json& j, const StageLatency& l);
void to_json(nlohmann::json& j, const Grasp& g);
void to_json(nlohmann::json& j, const GraspArray& m);
void to_json(nlohmann::json& j, const EdgeStatus& m);
void to_json(nlohmann::json& j, const JointCommand& m);
void to_json(nlohmann::json& j, const JointState& m);
void to_json(nlohmann::json& j, const GripperCommand& m);
void to_json(nlohmann::json& j, const GripperState& m);

}  // namespace grconv::msg
