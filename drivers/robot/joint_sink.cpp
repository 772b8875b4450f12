#include "drivers/robot/joint_sink.hpp"

#include <cmath>
#include <set>

#include "model/base/error.hpp"

namespace grconv::robot {

void check_joint_names(std::span<const std::string> names) {
  if (names.empty()) throw Error("joint sink: no joint names");
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (n.empty()) throw Error("joint sink: empty joint name");
    if (!seen.insert(n).second) throw Error("joint sink: joint '" + n + "' named twice");
  }
}

void check_positions(std::span<const double> positions, size_t expected, const char* sink) {
  if (positions.size() != expected)
    throw Error(std::string(sink) + ": " + std::to_string(positions.size()) + " positions for " +
                std::to_string(expected) + " joints");
  for (double p : positions)
    if (!std::isfinite(p)) throw Error(std::string(sink) + ": non-finite joint position");
}

}  // namespace grconv::robot
