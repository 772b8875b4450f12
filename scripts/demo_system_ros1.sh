#!/usr/bin/env bash
# The demo's system half on ROS 1 (`./run demo --robot ros1`): a real ROS 1 master (Debian's roscore) on a
# free loopback port, the ROS 1 simulated Baxter (the Baxter SDK's topics), the controller driving it as it
# drives a real Baxter (--joint-sink ros1), and the edge node, whose grasps still reach the controller over DDS.
set -euo pipefail
build_dir=$1 model=$2 scene=$3
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$build_dir/firmware-host"
log="$root/out/demo/logs"
mkdir -p "$log"
if [[ ! -x "$bin/grconv-controller" ]] || ! "$bin/grconv-sim-baxter" --help | grep -q -- --ros1; then
  echo "demo: this build has no ROS 1 support (configure with GRCONV_WITH_ROS1=ON)" >&2
  exit 1
fi
command -v roscore >/dev/null || { echo "demo: roscore is missing (scripts/setup.sh installs ros-core)" >&2; exit 1; }
export CYCLONEDDS_URI="file://$root/drivers/dds/loopback.xml"
export GRCONV_DDS_DOMAIN=${GRCONV_DDS_DOMAIN:-$((40 + RANDOM % 150))}
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
export ROS_HOME="$root/out/demo/ros" ROS_LOG_DIR="$root/out/demo/ros/log"
mkdir -p "$ROS_LOG_DIR"

pids=()
core_pid=""
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [[ -n $core_pid ]] && kill -INT -- "-$core_pid" 2>/dev/null || true  # roscore and its children
  wait 2>/dev/null || true
}
trap cleanup EXIT

echo "== ROS 1: roscore on $ROS_MASTER_URI"
setsid roscore -p "$port" > "$log/roscore.log" 2>&1 &
core_pid=$!
for _ in $(seq 120); do
  /usr/bin/python3 -c "import socket; socket.create_connection(('127.0.0.1', $port), 0.2)" 2>/dev/null && break
  sleep 0.5
done

source_arg="cornell:$scene"
camera_args=(--scene-camera "$scene/camera.json")
echo "== system: grconv-sim-baxter --ros1, grconv-controller --joint-sink ros1, grconv-edge ($source_arg)"
"$bin/grconv-sim-baxter" --ros1 --duration 300 > "$log/sim.log" 2>&1 & pids+=($!)
"$bin/grconv-controller" --joint-sink ros1 --cycles 1 --timeout 240 --grasp-timeout 30 \
  --plot "$root/out/demo/joints.png" "${camera_args[@]}" > "$log/controller.log" 2>&1 &
controller=$!
"$bin/grconv-edge" --source "$source_arg" --model "$model" --rate 2 --frames 1000 > "$log/edge.log" 2>&1 & pids+=($!)
echo "== controller (pick-and-place over ROS 1, one cycle):"
status=0
wait "$controller" || status=$?
cat "$log/controller.log"
if [[ $status -eq 0 ]]; then
  echo "demo: pick-and-place completed over ROS 1"
else
  echo "demo: controller exited with status $status (logs in $log)" >&2
  exit "$status"
fi
