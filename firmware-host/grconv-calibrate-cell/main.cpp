// grconv-calibrate-cell: calibrates a fixed camera against the arm (eye-to-hand) with one command. It drives the arm
// through stations generated for it (in the camera's view, within reach and limits, spread in rotation), takes a
// frame from the live camera at each settled station, finds the board, solves hand-eye with held-out stations to
// validate, and writes the hand-eye file grconv-controller --hand-eye reads. docs/controller.md, "Calibrating a cell".
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/stop_signal.hpp"
#include "grconv-calibrate-cell/cell_run.hpp"
#include "model/base/error.hpp"

int main(int argc, char** argv) {
  using namespace grconv;
  CLI::App app{"grconv-calibrate-cell: drive the arm through calibration stations and write the hand-eye file"};
  cell::RunOptions o;
  std::string limb = "left", board = "9x6", method = "best";
  std::vector<double> board_offset;
  app.add_option("--out", o.out, "The hand-eye file to write (only when every bound holds)")->required();
  app.add_option("--source", o.source,
                 "The camera, as grconv-edge --source: ros2:NS, ros1:NS, v4l2:/dev/videoN, replay:DIR")
      ->required();
  app.add_option("--camera-id", o.camera_id,
                 "The camera's id, written as the file's camera_id (grconv-edge "
                 "--camera-id)")
      ->capture_default_str();
  app.add_option("--intrinsics", o.intrinsics, "Intrinsics JSON instead of the camera's own (CameraInfo)");
  app.add_flag("--refine-intrinsics", o.refine_intrinsics,
               "Re-estimate the intrinsics from the station frames, use them and report how far they moved");
  app.add_option("--intrinsics-out", o.intrinsics_out, "With --refine-intrinsics: write them (intrinsics JSON)");
  app.add_option("--camera-guess", o.camera_guess, "A rough camera pose (a hand-eye file) to place the stations");
  app.add_option("--scene-camera", o.scene_camera,
                 "A rough camera pose: a synthetic scene's camera.json on the demo "
                 "table (default: the demo camera)");
  app.add_option("--joint-sink", o.joint_sink, "The arm, as grconv-controller --joint-sink: dds, ros1, can:WHERE")
      ->capture_default_str();
  app.add_option("--can-config", o.can_config, "CAN bus configuration (as grconv-controller)");
  app.add_option("--robot-namespace", o.robot_namespace, "The DDS arm's topics under rt/NS/robot/...");
  app.add_option("--limb", limb, "left or right")->capture_default_str();
  app.add_option("--hand-to-tip", o.hand_to_tip_m, "Tool centre point past the hand (m; default: electric gripper)");
  app.add_option("--board", board, "Chessboard inner corners COLSxROWS")->capture_default_str();
  app.add_option("--square", o.cell.board.square, "Chessboard square side (m)")->capture_default_str();
  app.add_option("--board-offset", board_offset, "The board's centre in the tool frame, x y z (m; rough)")->expected(3);
  app.add_option("--stations", o.cell.stations, "Stations to visit")->capture_default_str();
  app.add_option("--board-distance", o.cell.board_distance_m, "Board centre from the camera (m)")
      ->capture_default_str();
  app.add_option("--spread", o.cell.spread_m, "Board centres within ± this across the view (m)")->capture_default_str();
  app.add_option("--max-tilt", o.cell.max_tilt_deg, "Largest board tilt from the camera axis (deg)")
      ->capture_default_str();
  app.add_option("--max-yaw", o.cell.max_yaw_deg, "Largest board turn about its normal (deg)")->capture_default_str();
  app.add_option("--speed-scale", o.cell.speed_scale, "Fraction of the joint speed limits")->capture_default_str();
  app.add_option("--max-accel", o.cell.max_accel_rad_s2, "Joint acceleration limit (rad/s²)")->capture_default_str();
  app.add_option("--settle-timeout", o.cell.settle_timeout_s,
                 "Fault when a station has not settled this long after "
                 "its trajectory (s)")
      ->capture_default_str();
  app.add_option("--still-time", o.cell.still_s, "Settled: still at the station this long (s)")->capture_default_str();
  app.add_option("--min-stations", o.cell.min_stations, "Fewest stations with the board")->capture_default_str();
  app.add_option("--min-rotation-spread", o.cell.min_rotation_spread_deg,
                 "Smallest RMS rotation about the second principal axis (deg)")
      ->capture_default_str();
  app.add_option("--max-residual-mm", o.cell.max_residual_mm, "Largest held-out RMS residual (mm)")
      ->capture_default_str();
  app.add_option("--max-residual-deg", o.cell.max_residual_deg, "Largest held-out RMS residual (deg)")
      ->capture_default_str();
  app.add_option("--method", method, "best, tsai, park, horaud, andreff, daniilidis")->capture_default_str();
  app.add_option("--rate", o.rate_hz, "Command rate (Hz)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--timeout", o.timeout_s, "Give up (exit 2) after this many seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--domain", o.domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  program::stop_on_signals();
  try {
    o.limb = kin::parse_limb(limb);
    o.method = calib::parse_hand_eye_method(method);
    const auto x = board.find('x');
    if (x == std::string::npos) throw Error("--board must be COLSxROWS inner corners, e.g. 9x6");
    try {
      o.cell.board.cols = std::stoi(board.substr(0, x));
      o.cell.board.rows = std::stoi(board.substr(x + 1));
    } catch (const std::exception&) {
      throw Error("--board must be COLSxROWS inner corners, e.g. 9x6 (got '" + board + "')");
    }
    if (!board_offset.empty()) o.cell.board_centre_in_tool_m = {board_offset[0], board_offset[1], board_offset[2]};
    return cell::run_cell_calibration(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-calibrate-cell: error: %s\n", e.what());
    return 1;
  }
}
