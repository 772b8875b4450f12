#!/usr/bin/env bash
# The aarch64 edge node end to end: builds the whole project for arm64 against Debian's arm64
# libraries (scripts/arm64_sysroot.sh; the cross-edge preset), builds and smoke-tests the arm64 .deb with
# its programs run under qemu-user, then runs Arm64Edge.* from the native test_edge: the arm64 grconv-edge
# under qemu publishes over loopback DDS to x86-64 subscribers, and its grasps equal the x86-64 node's.
# Usage: scripts/cross_edge_test.sh [native-build-dir] (default build/release; it must have test_edge and
# grconv-echo built). GRCONV_JOBS sets the build parallelism. Correctness only: qemu timings mean nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
native=${1:-build/release}
build=$root/build/cross-edge
sysroot=$root/build/arm64-sysroot
jobs=${GRCONV_JOBS:-2}
start=$SECONDS

scripts/arm64_sysroot.sh "$sysroot"
if [[ ! -f "$build/build.ninja" ]]; then
  cmake --preset cross-edge >/dev/null
fi
# The arm64 .deb (packaging/build_deb.sh builds every program first); its programs run under qemu.
GRCONV_JOBS=$jobs GRCONV_DEB_RUNNER="qemu-aarch64-static -cpu cortex-a76 -L $sysroot" packaging/build_deb.sh "$build"
arch=$(dpkg-deb --field "$(ls -t "$build"/grconv-edge_*.deb | head -1)" Architecture)
if [[ "$arch" != arm64 ]]; then
  echo "cross_edge_test: FAIL the package is for $arch, not arm64" >&2
  exit 1
fi
echo "cross_edge_test: arm64 build and package in $((SECONDS - start)) s"

log=$(mktemp)
trap 'rm -f "$log"' EXIT
GRCONV_ARM64_EDGE="$build/firmware-host/grconv-edge" \
  GRCONV_ARM64_QEMU="$build/qemu-aarch64.sh" "$native/tests/test_edge" --gtest_filter='Arm64Edge.*' | tee "$log"
if grep -q "SKIPPED" "$log" || ! grep -q "\[  PASSED  \] 1 test" "$log"; then
  echo "cross_edge_test: FAIL Arm64Edge did not run and pass" >&2
  exit 1
fi
echo "cross_edge_test: passed in $((SECONDS - start)) s"
