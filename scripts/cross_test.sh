#!/usr/bin/env bash
# Cross-builds the kernels, the int8 executor and their tests for aarch64 (the `cross` preset) and runs them
# under qemu-user once per emulated core, each checking that the hwcap probe picks the ISA that core has:
#   cortex-a53  plain NEON (no dot product: the fallback)   -> neon
#   cortex-a76  ARMv8.2-A + dotprod (the target floor)       -> neon_dotprod
#   max         everything qemu has, I8MM included           -> neon_i8mm
# Correctness only: timings under qemu mean nothing. Usage: scripts/cross_test.sh [build-dir]
# (GRCONV_CROSS_CPUS="cortex-a76 max" limits the cores; GRCONV_JOBS sets the build and test parallelism).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/cross}
jobs=${GRCONV_JOBS:-2}
cpus=${GRCONV_CROSS_CPUS:-cortex-a76 max cortex-a53}

for tool in aarch64-linux-gnu-g++ qemu-aarch64-static; do
  if ! command -v "$tool" >/dev/null; then
    echo "cross_test: $tool is missing (GRCONV_INSTALL_CROSS=1 scripts/setup.sh installs it)" >&2
    exit 1
  fi
done

expected_isa() {
  case "$1" in
    cortex-a53|cortex-a57|cortex-a72|cortex-a35) echo neon ;;
    cortex-a76|neoverse-n1) echo neon_dotprod ;;
    max) echo neon_i8mm ;;
    *) echo "" ;;
  esac
}

start=$SECONDS
cmake -S . -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$PWD/toolchains/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DGRCONV_KERNELS_ONLY=ON -DGRCONV_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$jobs"
echo "cross_test: built in $((SECONDS - start)) s"

status=0
for cpu in $cpus; do
  t0=$SECONDS
  echo "cross_test: ctest under qemu -cpu $cpu (expects ISA $(expected_isa "$cpu"))"
  if ! GRCONV_QEMU_CPU=$cpu GRCONV_EXPECT_BEST_ISA=$(expected_isa "$cpu") GRCONV_ISA= \
      ctest --test-dir "$build" -j "$jobs" --output-on-failure --timeout 600; then
    echo "cross_test: FAILED under -cpu $cpu" >&2
    status=1
  fi
  echo "cross_test: -cpu $cpu took $((SECONDS - t0)) s"
done
echo "cross_test: total $((SECONDS - start)) s"
exit $status
