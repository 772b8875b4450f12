#!/usr/bin/env bash
# The demo (called by `./run demo`): the bundled default model on the bundled sample scene, end to end.
#   1. grconv infer on one frame → the grasps, printed
#   2. the edge node replays the scene over DDS (loopback only), the controller picks the best grasp,
#      the simulated Baxter executes pick-and-place, and grconv-echo shows what went over the wire.
set -euo pipefail
build_dir=$1
shift || true
# --robot dds (default): the simulated arm over DDS; --robot ros1: the ROS 1 simulated Baxter on a real roscore,
# driven exactly as a real Baxter (scripts/demo_system.sh).
# --calibrate: first calibrate the camera with grconv-calibrate-cell against a simulated camera that sees the board
# the simulated arm holds, then pick with the file it wrote.
robot=dds calibrate=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --robot) robot=${2:-}; shift 2 || shift ;;
    --robot=*) robot=${1#--robot=}; shift ;;
    --calibrate) calibrate=calibrate; shift ;;
    *) echo "demo: unknown option $1 (expected --robot dds|ros1, --calibrate)" >&2; exit 2 ;;
  esac
done
if [[ $robot != dds && $robot != ros1 ]]; then
  echo "demo: --robot '$robot': expected dds or ros1" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$build_dir/firmware-host"
out="$root/out/demo"
mkdir -p "$out"

model="$root/models/default_int8.grcv"
scene="$root/scenes"
frame_rgb=$scene/pcd0000r.png
frame_depth=${frame_rgb%r.png}d.tiff
echo "== grconv infer: $(basename "$model") on $(basename "$frame_rgb")"
"$bin/grconv" infer --model "$model" --rgb "$frame_rgb" --depth "$frame_depth" --out "$out" --grasps 3
cat "$out/grasps.json"
echo

exec "$root/scripts/demo_system.sh" "$build_dir" "$model" "$scene" "$robot" $calibrate
