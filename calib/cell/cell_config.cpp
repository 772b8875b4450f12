#include "calib/cell/cell_config.hpp"

#include <cmath>
#include <string>

#include "model/base/error.hpp"

namespace grconv::cell {
namespace {

void positive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0)) throw Error(std::string("cell calibration: ") + name + " must be positive");
}

}  // namespace

void CellConfig::validate() const {
  board.validate();
  if (!board_centre_in_tool_m.allFinite()) throw Error("cell calibration: the board mount is not finite");
  if (stations < 1) throw Error("cell calibration: stations must be at least 1");
  positive(board_distance_m, "board distance");
  if (!(spread_m >= 0)) throw Error("cell calibration: spread must not be negative");
  if (!(max_tilt_deg >= 0 && max_tilt_deg <= 60)) throw Error("cell calibration: max tilt must be within 0 … 60°");
  if (!(max_yaw_deg >= 0 && max_yaw_deg <= 180)) throw Error("cell calibration: max yaw must be within 0 … 180°");
  if (!(speed_scale > 0 && speed_scale <= 1)) throw Error("cell calibration: speed scale must be within (0, 1]");
  for (const auto& [v, name] : {std::pair{max_accel_rad_s2, "max acceleration"},
                                {settle_rad, "settle tolerance"},
                                {still_rad_s, "still speed"},
                                {still_s, "still time"},
                                {settle_timeout_s, "settle timeout"},
                                {joint_state_timeout_s, "joint-state timeout"},
                                {capture_timeout_s, "capture timeout"},
                                {max_residual_mm, "residual bound (mm)"},
                                {max_residual_deg, "residual bound (deg)"}})
    positive(v, name);
  if (!(hold_out_fraction > 0 && hold_out_fraction < 0.5))
    throw Error("cell calibration: hold-out fraction must be within (0, 0.5)");
  if (min_stations < 5) throw Error("cell calibration: min stations must be at least 5 (3 to solve, 2 to validate)");
  if (give_up_after < 1) throw Error("cell calibration: give-up count must be at least 1");
}

}  // namespace grconv::cell
