#pragma once
// JSON form of decoded grasps (grasps.json, eval reports): row, col, angle (rad and degrees), length, width,
// quality and the rectangle corners [[row, col] × 4].
#include <vector>

#include <nlohmann/json.hpp>

#include "model/runtime/decode/grasp.hpp"

namespace grconv {

nlohmann::json grasp_to_json(const Grasp& grasp);
nlohmann::json grasps_to_json(const std::vector<Grasp>& grasps);

}  // namespace grconv
