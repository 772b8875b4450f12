#!/usr/bin/env bash
# Second half of the demo: the whole system as separate processes over Cyclone DDS on loopback.
#   grconv-sim-baxter (simulated arm) ← grconv-controller (grasps → hand-eye → IK → pick-and-place)
#   ← grconv-edge (camera frames → network → grasps), with grconv-echo printing one GraspArray.
set -euo pipefail
build_dir=$1 model=$2 scene=$3
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$build_dir/firmware-host"
export GRCONV_DDS_DOMAIN=${GRCONV_DDS_DOMAIN:-$((40 + RANDOM % 150))}  # keep demos apart from tests
log="$root/out/demo/logs"
mkdir -p "$log"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

source_arg="cornell:$scene"
camera_args=(--scene-camera "$scene/camera.json")

echo "== system: grconv-sim-baxter, grconv-controller, grconv-edge ($source_arg) on DDS domain $GRCONV_DDS_DOMAIN"
"$bin/grconv-sim-baxter" --duration 300 > "$log/sim.log" 2>&1 & pids+=($!)
"$bin/grconv-controller" --cycles 1 --timeout 240 --grasp-timeout 30 --plot "$root/out/demo/joints.png" "${camera_args[@]}" > "$log/controller.log" 2>&1 &
controller=$!
"$bin/grconv-edge" --source "$source_arg" --model "$model" --rate 2 --frames 1000 > "$log/edge.log" 2>&1 & pids+=($!)
echo "== one GraspArray from rt/grconv/grasps:"
"$bin/grconv-echo" rt/grconv/grasps --count 1 --timeout 60 || echo "(no grasps received within 60 s)"
echo "== controller (pick-and-place, one cycle):"
status=0
wait "$controller" || status=$?
cat "$log/controller.log"
if [[ $status -eq 0 ]]; then
  echo "demo: pick-and-place completed"
else
  echo "demo: controller exited with status $status (logs in $log)" >&2
  exit "$status"
fi
