#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, in the asan preset's build: clang, ASan + UBSan + libFuzzer coverage
# over the whole tree) and runs each one for a bounded time on its committed seed corpus
# (fuzz/corpus/<target>/); fails when any target crashes, leaks, hits a sanitizer report, times out on one
# input or lets anything but grconv::Error escape.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]     (default 10)
# Environment: GRCONV_FUZZ_JOBS build parallelism (default 1), GRCONV_FUZZ_BUILD build folder (build/asan),
# GRCONV_FUZZ_SEED libFuzzer's random seed (default 1: CI replays the corpus and mutates it the same way each run;
# open-ended fuzzing outside CI takes another seed or none, and what it finds becomes corpus entries and tests).
# New inputs found go to a scratch folder (the committed seeds are never modified); crashing inputs are kept
# in <build>/crashes/<target>/ — turn each into a fixed bug and a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seconds=${1:-10}
build=${GRCONV_FUZZ_BUILD:-$root/build/asan}
jobs=${GRCONV_FUZZ_JOBS:-1}
seed=${GRCONV_FUZZ_SEED:-1}
start=$(date +%s)

if [[ ! -f "$build/build.ninja" ]]; then
  cmake --preset asan -B "$build" >/dev/null
fi
mapfile -t targets < <(cd fuzz && ls fuzz_*.cpp | sed 's/\.cpp$//')
nice -n 10 cmake --build "$build" -j "$jobs" --target "${targets[@]}"
targets=("${targets[@]/#/fuzz/}")  # the executables are in <build>/fuzz/
built=$(date +%s)

# Longest input per target (libFuzzer's default is max(4 KiB, the largest seed), too short for the size-driven
# paths: an .npy header beyond numpy's 10000-byte cap, a pickle that copies a large container again and again,
# an archive member that inflates beyond its header). Binary containers get 1 MiB, text files 64-256 KiB;
# fixed-size wire formats keep the default.
declare -A max_len=(
  [npy]=1048576 [npz]=1048576 [model_file]=1048576 [int8_model_file]=1048576 [torch_checkpoint]=1048576
  [pickle]=1048576 [cornell_pcd]=262144 [cornell_grasps]=262144 [jacquard_grasps]=262144
  [calib_files]=65536 [pick_place_config]=65536 [scene_camera]=65536 [can_bus_config]=65536
  [dds_wire]=8192  # the largest valid sample is about 6 KB
  # Camera messages and V4L2 buffers: room for frames a few times the 32x24 seeds; message sequences of several.
  [ros1_camera]=65536 [dds_camera]=65536 [camera_pairing]=131072 [v4l2_frames]=16384 [ros1_baxter]=16384
)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=()
for t in "${targets[@]}"; do
  name=${t#fuzz/fuzz_}
  seeds=fuzz/corpus/$name
  if [[ ! -d "$seeds" ]] || [[ -z "$(ls -A "$seeds")" ]]; then
    echo "FAIL $t: no seed corpus in $seeds"
    failed+=("$t")
    continue
  fi
  mkdir -p "$work/corpus/$name" "$work/artifacts/$name" "$work/tmp/$name"
  log=$work/$name.log
  len_option=()
  [[ -n "${max_len[$name]:-}" ]] && len_option=(-max_len="${max_len[$name]}")
  if TMPDIR=$work/tmp/$name nice -n 10 "$build/$t" "${len_option[@]}" -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/$name/" "$work/corpus/$name" "$seeds" >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 || true)
    printf 'ok   %-28s %8s runs  %s\n' "${t#fuzz/}" "${runs:-?}" "$cov"
  else
    echo "FAIL $t (log tail below)"
    tail -n 40 "$log"
    mkdir -p "$build/crashes/$name"
    cp -f "$work/artifacts/$name"/* "$build/crashes/$name/" 2>/dev/null || true
    echo "     crashing input(s) kept in $build/crashes/$name/"
    failed+=("$t")
  fi
done
end=$(date +%s)
echo "fuzz: ${#targets[@]} targets x ${seconds} s; build $((built - start)) s, total $((end - start)) s"
if ((${#failed[@]})); then
  echo "fuzz: FAILED: ${failed[*]}"
  exit 1
fi
