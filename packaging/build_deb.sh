#!/usr/bin/env bash
# Builds the grconv-edge .deb (and grconv-tools on amd64) for this machine's architecture (amd64 here; arm64 when run on an arm64 board
# or container: the package needs the target's OpenCV and Cyclone DDS, so it is built natively) and
# smoke-tests it: `dpkg-deb -x` into a scratch root, the expected files are there, the unit points at the
# installed binary, and the installed `grconv-edge --help` runs and finds the installed data folder.
# It also checks each package's Depends: against what its programs need (packaging/check_depends.py), and that
# the edge node holds no controller code and, built without ROS 1, needs no ROS library.
# Usage: packaging/build_deb.sh [build-dir]   (default build/pkg; GRCONV_JOBS sets the parallelism)
# A cross build dir (the cross-edge preset) gives the arm64 package; GRCONV_DEB_RUNNER then names the command
# that runs the installed target programs (scripts/cross_edge_test.sh: qemu-aarch64-static with the sysroot).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/pkg}
jobs=${GRCONV_JOBS:-2}
read -r -a runner <<<"${GRCONV_DEB_RUNNER:-}"

# The edge package's grconv-edge is built without its ROS 1 support unless GRCONV_DEB_EDGE_ROS1=ON (then it
# depends on roscpp's libraries): most boards run ROS 2 or no ROS at all.
edge_ros1=${GRCONV_DEB_EDGE_ROS1:-OFF}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr -DGRCONV_WITH_DDS=ON \
  -DGRCONV_EDGE_ROS1="$edge_ros1" >/dev/null
# The programs of the packages this build makes (firmware-host/CMakeLists.txt writes the list; a cross build
# packages the edge programs only), without the tests and benchmarks.
mapfile -t programs < "$build/packaging/programs.txt"
cmake --build "$build" -j "$jobs" --target "${programs[@]}"
(cd "$build" && cpack -G DEB >/dev/null)
deb=$(ls -t "$build"/grconv-edge_*.deb | head -1)
echo "build_deb: $deb"
dpkg-deb --field "$deb" Package Version Architecture Depends

root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
dpkg-deb -x "$deb" "$root"
fail=0
check() {  # check DESCRIPTION COMMAND...
  if "${@:2}"; then echo "build_deb: ok   $1"; else echo "build_deb: FAIL $1" >&2; fail=1; fi
}
unit="$root/usr/lib/systemd/system/grconv-edge.service"
[[ -f "$unit" ]] || unit="$root/lib/systemd/system/grconv-edge.service"
exec_path=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$unit" 2>/dev/null || true)
check "edge node installed" test -x "$root/usr/bin/grconv-edge"
check "grconv-bench and grconv-echo installed" test -x "$root/usr/bin/grconv-bench" -a -x "$root/usr/bin/grconv-echo"
check "no offline tools in the edge package (grconv, controller, simulators)" bash -c \
  "! ls '$root/usr/bin' | grep -qv -e '^grconv-edge$' -e '^grconv-bench$' -e '^grconv-echo$'"
check "installed grconv-bench lists its ISAs" bash -c "${runner[*]} '$root/usr/bin/grconv-bench' --list-isas | grep -qx scalar"
check "sample scenes in share/grconv/scenes" test -f "$root/usr/share/grconv/scenes/camera.json" -a \
  -f "$root/usr/share/grconv/scenes/pcd0000r.png"
check "systemd unit installed" test -f "$unit"
check "unit runs the installed binary ($exec_path)" test -x "$root$exec_path"
check "loopback DDS configuration in share/grconv/dds" test -f "$root/usr/share/grconv/dds/loopback.xml"
check "service configuration in /etc/grconv" test -f "$root/etc/grconv/edge.toml" -a -f "$root/etc/grconv/cyclonedds.xml"
check "configuration files are conffiles" bash -c "dpkg-deb -I '$deb' conffiles | grep -qx /etc/grconv/edge.toml"
check "models folder (default model path)" test -d "$root/usr/share/grconv/models"
check "installed grconv-edge --help runs" bash -c "${runner[*]} '$root/usr/bin/grconv-edge' --help | grep -q -- --isa"
if command -v systemd-analyze >/dev/null; then
  # Only the unit's own syntax: ExecStart names /usr/bin, which exists only in the scratch root.
  check "unit parses (systemd-analyze verify)" bash -c \
    "systemd-analyze verify '$unit' 2>&1 | grep -v -e 'is not executable' -e 'No such file' | (! grep -qi -e error -e invalid -e unknown -e 'missing')"
fi
# The package carries the default model (float and int8), and the installed node finds it inside the install
# (its data folder is resolved from the binary's location) and runs a frame with it.
models=$(find "$root/usr/share/grconv/models" -name 'default*.grcv' | wc -l)
check "default model bundled (float and int8)" test "$models" -ge 2
run_log="$root/run.log"
CYCLONEDDS_URI="file://$root/usr/share/grconv/dds/loopback.xml" timeout 120 \
  "${runner[@]}" "$root/usr/bin/grconv-edge" --source "cornell:$root/usr/share/grconv/scenes" --frames 1 >"$run_log" 2>&1 && run_rc=0 || run_rc=$?
check "installed node runs one frame with the bundled model" test "$run_rc" = 0
check "it loaded the installed model" grep -q "$root/usr/share/grconv/models/default_int8.grcv" "$run_log"
forbid=()
if [[ "$(sed -n 's/^GRCONV_EDGE_ROS1:BOOL=//p' "$build/CMakeCache.txt")" != ON ]]; then
  forbid=(--forbid '^libros' --forbid '^libroscpp' --forbid '^librosconsole' --forbid '^libxmlrpcpp' --forbid '^libcpp_common')
fi
check "edge Depends: is what its programs need${forbid:+ (no ROS library)}" \
  packaging/check_depends.py "$deb" "$root" "${forbid[@]}"
# The edge node is camera -> network -> DDS: no pick-and-place task, kinematics, cell calibration or controller.
edge_symbols="$root/grconv-edge.symbols"
nm -C "$root/usr/bin/grconv-edge" >"$edge_symbols" 2>/dev/null || true
check "grconv-edge has its symbols (for the next check)" grep -q ' grconv::camera::' "$edge_symbols"
check "no controller code in grconv-edge" bash -c "! grep -E ' grconv::(task|kin|cell|controller|robot)::' '$edge_symbols'"
tools_deb=$(ls -t "$build"/grconv-tools_*.deb 2>/dev/null | head -1 || true)
if [[ "$(dpkg-deb --field "$deb" Architecture)" == amd64 ]]; then
  check "grconv-tools package built ($tools_deb)" test -n "$tools_deb"
  tools_files=$(dpkg-deb -c "$tools_deb")
  check "the CLI and the controller are in grconv-tools" bash -c \
    "grep -q ' ./usr/bin/grconv$' <<<'$tools_files' && grep -q ' ./usr/bin/grconv-controller$' <<<'$tools_files'"
  tools_root="$root/tools"
  mkdir -p "$tools_root"
  dpkg-deb -x "$tools_deb" "$tools_root"
  check "tools Depends: is what its programs need" packaging/check_depends.py "$tools_deb" "$tools_root"
fi
[[ $fail == 0 ]] && echo "build_deb: package smoke test passed"
exit $fail
