#!/usr/bin/env bash
# The screenshot in docs/visualize.md: Debian's RViz 1.14 with ros1/rviz/grconv.rviz under Xvfb, on the demo
# scene (grconv-edge on scenes/ with the bundled int8 model, grconv-controller and grconv-sim-baxter as in
# ./run demo, both --ros1-publish, a roscore on a free loopback port), captured with ImageMagick's `import`.
# Fails unless RViz shows the overlay and the markers (the capture is checked for the overlay's and the
# number of colours; a blank screen has a handful). ImageMagick by its Debian path (/usr/bin).
#   scripts/rviz_screenshot.sh BUILD_DIR OUT.png
set -euo pipefail
build_dir=${1:?usage: rviz_screenshot.sh BUILD_DIR OUT.png}
out=${2:?usage: rviz_screenshot.sh BUILD_DIR OUT.png}
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$build_dir/firmware-host"
for p in rviz Xvfb /usr/bin/import /usr/bin/convert roscore; do
  command -v "$p" >/dev/null || { echo "rviz_screenshot: $p is missing (scripts/setup.sh installs rviz xvfb imagemagick)" >&2; exit 1; }
done
work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

free_port() { /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)
display=:$((100 + $$ % 400))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros ROS_LOG_DIR=$work/ros/log
unset ROS_HOSTNAME
export CYCLONEDDS_URI=file://$root/drivers/dds/loopback.xml GRCONV_DDS_DOMAIN=$((20 + $$ % 200))
export LIBGL_ALWAYS_SOFTWARE=1

Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp >"$work/xvfb.log" 2>&1 & pids+=($!)
roscore -p "$port" >"$work/roscore.log" 2>&1 & pids+=($!)
for _ in $(seq 100); do /usr/bin/python3 -c "import rosgraph, sys; sys.exit(0 if rosgraph.is_master_online() else 1)" 2>/dev/null && break; sleep 0.2; done

"$bin/grconv-sim-baxter" >"$work/sim.log" 2>&1 & pids+=($!)
"$bin/grconv-controller" --ros1-publish --cycles 0 --scene-camera "$root/scenes/camera.json" >"$work/controller.out" 2>"$work/controller.log" & pids+=($!)
"$bin/grconv-edge" --source "cornell:$root/scenes" --model "$root/models/default_int8.grcv" --rate 2 --loop --ros1-publish \
  >"$work/edge.log" 2>&1 & pids+=($!)
DISPLAY=$display rviz -d "$root/ros1/rviz/grconv.rviz" >"$work/rviz.log" 2>&1 & pids+=($!)

# RViz draws what it has once a second at least; give it the markers, the overlay and the target, then look.
/usr/bin/python3 - <<'PY' || { echo "rviz_screenshot: no markers / overlay / target over ROS 1" >&2; tail -5 "$work"/*.log >&2; exit 1; }
import rospy, sys, threading
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray
rospy.init_node('rviz_screenshot_wait', anonymous=True, disable_signals=True)
seen, done = set(), threading.Event()
def mark(name):
    seen.add(name)
    if len(seen) == 3: done.set()
rospy.Subscriber('/grconv/markers', MarkerArray, lambda m: len(m.markers) > 1 and mark('markers'))
rospy.Subscriber('/grconv/overlay', Image, lambda m: mark('overlay'))
rospy.Subscriber('/grconv/target', PoseStamped, lambda m: mark('target'))
sys.exit(0 if done.wait(90) else 1)
PY
sleep 5
DISPLAY=$display /usr/bin/import -window root "$out"
# The capture shows RViz, not a blank screen: many distinct colours.
colours=$(/usr/bin/convert "$out" -format %k info:)
if (( colours < 500 )); then echo "rviz_screenshot: $out has only $colours colours (RViz did not draw?)" >&2; tail -20 "$work/rviz.log" >&2; exit 1; fi
echo "rviz_screenshot: wrote $out ($colours colours)"
