#!/usr/bin/env bash
# The demo (called by `./run demo`): the bundled default model on the bundled sample scene, end to end.
#   1. grconv infer on one frame → the grasps, printed
#   2. the edge node replays the scene over DDS (loopback only), the controller picks the best grasp,
#      the simulated Baxter executes pick-and-place, and grconv-echo shows what went over the wire.
set -euo pipefail
build_dir=$1
shift || true
# --robot dds (default): the simulated arm over DDS; --robot ros1: the ROS 1 simulated Baxter on a real roscore,
# driven exactly as a real Baxter (scripts/demo_system_ros1.sh).
robot=dds
while [[ $# -gt 0 ]]; do
  case $1 in
    --robot) robot=${2:-}; shift 2 || shift ;;
    --robot=*) robot=${1#--robot=}; shift ;;
    *) echo "demo: unknown option $1 (expected --robot dds|ros1)" >&2; exit 2 ;;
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
export CYCLONEDDS_URI="file://$root/drivers/dds/loopback.xml"

model="$root/models/default_int8.grcv"
[[ -f "$model" ]] || model="$root/models/default.grcv"
scene="$root/scenes"
if [[ ! -f "$model" ]]; then
  ckpt="$root/../shared/models/grconvnet3_cornell_rgbd_ch16/epoch_30_iou_0.97"
  if [[ -f "$ckpt" ]]; then
    echo "demo: no bundled default model in models/; importing the reference checkpoint from ../shared" >&2
    "$bin/grconv" import --from "$ckpt" --out "$out/reference_ch16.grcv"
    model="$out/reference_ch16.grcv"
  else
    echo "demo: missing models/default.grcv (train it: docs/training.md) and ../shared is absent" >&2
    exit 1
  fi
fi

frame_rgb=$(ls "$scene"/*/pcd*r.png "$scene"/pcd*r.png 2>/dev/null | head -1 || true)
if [[ -z "$frame_rgb" ]]; then  # no bundled scene: a real Cornell frame from ../shared when present
  frame_rgb=$(ls "$root"/../shared/data/cornell/*/pcd*r.png 2>/dev/null | head -1 || true)
fi
if [[ -z "$frame_rgb" ]]; then
  echo "demo: no sample scene in scenes/ (generate one: grconv synth --seed 7 --count 4 --out scenes)" >&2
  exit 1
fi
frame_depth=${frame_rgb%r.png}d.tiff
echo "== grconv infer: $(basename "$model") on $(basename "$frame_rgb")"
"$bin/grconv" infer --model "$model" --rgb "$frame_rgb" --depth "$frame_depth" --out "$out" --grasps 3
cat "$out/grasps.json"
echo

if [[ -x "$bin/grconv-edge" && -x "$bin/grconv-controller" && -x "$bin/grconv-sim-baxter" ]]; then
  if [[ $robot == ros1 ]]; then
    exec "$root/scripts/demo_system_ros1.sh" "$build_dir" "$model" "$scene"
  fi
  exec "$root/scripts/demo_system.sh" "$build_dir" "$model" "$scene"
else
  echo "demo: edge node / controller not built in this configuration; stopping after inference" >&2
fi
