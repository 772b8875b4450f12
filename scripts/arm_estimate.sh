#!/usr/bin/env bash
# The static ARM latency estimate of docs/deploy.md in one command: cross-builds the aarch64 kernel objects
# (the `cross` preset's grconv_kernels), builds the native bench_layer_table (the executor's layer shapes and
# MACs), cuts the hot inner loop of every NEON kernel out of the objects' disassembly, runs llvm-mca-14 on it for
# cortex-a76, cortex-a78, cortex-a55 and neoverse-n1, and writes the per-layer roofline and board table.
# Every number it prints is a STATIC ESTIMATE, not a measurement.
# Usage: scripts/arm_estimate.sh [out-dir]   (default build/arm_estimate: arm_estimate.md, .json, loops/*.s)
# GRCONV_CROSS_BUILD / GRCONV_NATIVE_BUILD choose the build folders (build/cross, build/release).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/arm_estimate}
cross=${GRCONV_CROSS_BUILD:-build/cross}
native=${GRCONV_NATIVE_BUILD:-build/release}
jobs=${GRCONV_JOBS:-2}
mca=$(command -v llvm-mca-14 || command -v llvm-mca || true)

for tool in aarch64-linux-gnu-g++ aarch64-linux-gnu-objdump /usr/bin/python3; do
  if ! command -v "$tool" >/dev/null; then
    echo "arm_estimate: $tool is missing (GRCONV_INSTALL_CROSS=1 scripts/setup.sh installs the cross tools)" >&2
    exit 1
  fi
done
if [ -z "$mca" ]; then
  echo "arm_estimate: llvm-mca-14 is missing (Debian package llvm-14; scripts/setup.sh installs it)" >&2
  exit 1
fi

if [ ! -f "$cross/build.ninja" ]; then
  cmake -S . -B "$cross" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$PWD/toolchains/aarch64-linux-gnu.cmake" \
    -DCMAKE_BUILD_TYPE=Release -DGRCONV_KERNELS_ONLY=ON -DGRCONV_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$cross" -j "$jobs" --target grconv_kernels >/dev/null
if [ ! -f "$native/build.ninja" ]; then
  cmake -S . -B "$native" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$native" -j "$jobs" --target bench_layer_table >/dev/null

mkdir -p "$out"
"$native/bench/bench_layer_table" 16 32 >"$out/layers.jsonl"
/usr/bin/python3 scripts/arm_estimate.py report --objdump aarch64-linux-gnu-objdump \
  --obj-dir "$cross/kernels/CMakeFiles/grconv_kernels.dir/int8" --mca "$mca" --asm-dir "$out/loops" \
  --layers "$out/layers.jsonl" --markdown "$out/arm_estimate.md" --json "$out/arm_estimate.json"
cat "$out/arm_estimate.md"
echo "arm_estimate: written to $out/arm_estimate.md (the loops llvm-mca saw: $out/loops/)" >&2
