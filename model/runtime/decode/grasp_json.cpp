#include "model/runtime/decode/grasp_json.hpp"

#include <numbers>

#include "model/runtime/decode/grasp_rectangle.hpp"

namespace grconv {

nlohmann::json grasp_to_json(const Grasp& g) {
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& p : rectangle_from_detection(g).points) corners.push_back({p.row, p.col});
  return {{"row", g.row},         {"col", g.col},
          {"angle", g.angle},     {"angle_deg", double(g.angle) * 180.0 / std::numbers::pi},
          {"length", g.length},   {"width", g.width},
          {"quality", g.quality}, {"corners", corners}};
}

nlohmann::json grasps_to_json(const std::vector<Grasp>& grasps) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& g : grasps) a.push_back(grasp_to_json(g));
  return a;
}

}  // namespace grconv
