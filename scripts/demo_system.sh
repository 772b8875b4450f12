#!/usr/bin/env bash
# Second half of the demo: the whole system as separate processes on loopback.
#   grconv-sim-baxter (simulated arm) ← grconv-controller (grasps → hand-eye → IK → pick-and-place)
#   ← grconv-edge (camera frames → network → grasps over Cyclone DDS), with grconv-echo printing one GraspArray.
# Usage: demo_system.sh BUILD_DIR MODEL SCENE [dds|ros1] [calibrate]
#   dds (default): the simulated arm on Baxter's topics over DDS;
#   ros1: a real ROS 1 master (Debian's roscore) on a free loopback port, the simulated Baxter on the Baxter SDK's
#         ROS 1 topics, and the controller driving it as it drives a real Baxter (--joint-sink ros1). The
#         grasps still reach the controller over DDS.
#   calibrate: before the pick, grconv-calibrate-cell drives the arm through its stations and reads the board from a
#         simulated camera (the test camera of tests/controller/board_camera.cpp: the board rendered where the arm
#         holds it, seen from the scene's camera, published as a ROS 2 camera); the controller then picks with the
#         hand-eye file it wrote instead of the scene's camera.json.
set -euo pipefail
build_dir=$1 model=$2 scene=$3 robot=${4:-dds} calibrate=${5:-}
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$build_dir/firmware-host"
export GRCONV_DDS_DOMAIN=${GRCONV_DDS_DOMAIN:-$((40 + RANDOM % 150))}  # keep demos apart from tests
log="$root/out/demo/logs"
mkdir -p "$log"
pids=()
core_pid=""
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [[ -n $core_pid ]] && kill -INT -- "-$core_pid" 2>/dev/null || true  # roscore and its children
  wait 2>/dev/null || true
}
trap cleanup EXIT

sim_args=() controller_args=() edge_args=() over=""
if [[ $robot == ros1 ]]; then
  if [[ ! -x "$bin/grconv-controller" ]] || ! "$bin/grconv-sim-baxter" --help | grep -q -- --ros1; then
    echo "demo: this build has no ROS 1 support (configure with GRCONV_WITH_ROS1=ON)" >&2
    exit 1
  fi
  command -v roscore >/dev/null || { echo "demo: roscore is missing (scripts/setup.sh installs ros-core)" >&2; exit 1; }
  port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1
  unset ROS_HOSTNAME
  export ROS_HOME="$root/out/demo/ros" ROS_LOG_DIR="$root/out/demo/ros/log"
  mkdir -p "$ROS_LOG_DIR"
  echo "== ROS 1: roscore on $ROS_MASTER_URI"
  setsid roscore -p "$port" > "$log/roscore.log" 2>&1 &
  core_pid=$!
  for _ in $(seq 120); do
    /usr/bin/python3 -c "import socket; socket.create_connection(('127.0.0.1', $port), 0.2)" 2>/dev/null && break
    sleep 0.5
  done
  sim_args=(--ros1) controller_args=(--joint-sink ros1 --ros1-publish) over=" over ROS 1"
  edge_args=(--ros1-publish)  # the grasps, overlay and markers on ROS 1 too (docs/visualize.md)
fi

source_arg="cornell:$scene"
echo "== system: grconv-sim-baxter ${sim_args[*]}, grconv-controller ${controller_args[*]}, grconv-edge ($source_arg)" \
  "on DDS domain $GRCONV_DDS_DOMAIN"
"$bin/grconv-sim-baxter" "${sim_args[@]}" --duration 300 > "$log/sim.log" 2>&1 & pids+=($!)
# The controller uses only the arrays of the camera its calibration (here the scene's camera) is for.
camera_id=scene
camera_args=(--scene-camera "$scene/camera.json" --camera-id "$camera_id")
if [[ $calibrate == calibrate ]]; then
  hand_eye="$root/out/demo/hand_eye.json"
  arm=dds; [[ $robot == ros1 ]] && arm=ros1
  # The board rides 1 cm past the finger tips, its first inner corner (9×6, 25 mm) offset by half the board.
  cat > "$root/out/demo/board_camera.json" <<JSON
{"arm": "$arm", "scene_camera_file": "$scene/camera.json", "namespace": "camera", "rate_hz": 15,
 "tool_T_board": {"translation_m": [-0.1, -0.0625, 0.01], "rotation_xyzw": [0, 0, 0, 1]}}
JSON
  GRCONV_TEST_BOARD_CAMERA="$root/out/demo/board_camera.json" "$build_dir/tests/test_controller" \
    > "$log/board_camera.log" 2>&1 & board_camera=$!
  pids+=($board_camera)
  echo "== grconv-calibrate-cell${over}: stations → board frames → hand-eye file"
  rm -f "$hand_eye"
  if ! "$bin/grconv-calibrate-cell" "${controller_args[@]}" --out "$hand_eye" --source ros2:camera \
      --camera-id "$camera_id" \
      --scene-camera "$scene/camera.json" --timeout 120 > "$log/calibrate.log" 2> "$log/calibrate.err"; then
    cat "$log/calibrate.err" >&2
    echo "demo: calibration refused or failed (logs in $log)" >&2
    exit 1
  fi
  grep -E "stations \(|camera in base|wrote" "$log/calibrate.err" || true
  kill "$board_camera" 2>/dev/null || true
  camera_args=(--hand-eye "$hand_eye")  # its camera_id is the one the edge node sends
fi
"$bin/grconv-controller" "${controller_args[@]}" --cycles 1 --timeout 240 --grasp-timeout 30 \
  --plot "$root/out/demo/joints.png" "${camera_args[@]}" > "$log/controller.log" 2>&1 &
controller=$!
"$bin/grconv-edge" --source "$source_arg" --model "$model" --rate 2 --frames 1000 --camera-id "$camera_id" \
  ${edge_args[@]+"${edge_args[@]}"} \
  > "$log/edge.log" 2>&1 & pids+=($!)
# Where to look while it runs (docs/visualize.md): the grasps as numbers, the overlay image, RViz.
echo "== to see the grasps (ROS 2 on DDS domain $GRCONV_DDS_DOMAIN with rmw_cyclonedds_cpp and this CYCLONEDDS_URI):"
echo "     ros2 topic echo /grconv/grasps grconv_msgs/msg/GraspArray --qos-durability transient_local"
echo "     ros2 run rqt_image_view rqt_image_view /grconv/overlay"
echo "     rviz2 -d $root/ros2/rviz/grconv.rviz        # markers, overlay, TF (base -> camera), target"
if [[ $robot == ros1 ]]; then
  echo "   ROS 1 (ROS_MASTER_URI=$ROS_MASTER_URI, PYTHONPATH with $build_dir/drivers/ros1/visuals/python):"
  echo "     rostopic echo -n 1 /grconv/grasps; rostopic echo -n 1 /grconv/target"
  echo "     rviz -d $root/ros1/rviz/grconv.rviz"
else
  echo "   ROS 1: ./run demo --robot ros1 (then rostopic echo /grconv/grasps, rviz -d ros1/rviz/grconv.rviz)"
fi
echo "== one GraspArray from rt/grconv/grasps:"
"$bin/grconv-echo" rt/grconv/grasps --count 1 --timeout 60 || echo "(no grasps received within 60 s)"
echo "== controller (pick-and-place$over, one cycle):"
status=0
wait "$controller" || status=$?
cat "$log/controller.log"
if [[ $status -eq 0 ]]; then
  echo "demo: pick-and-place completed$over"
else
  echo "demo: controller exited with status $status (logs in $log)" >&2
  exit "$status"
fi
