#!/usr/bin/env bash
# `./run bench`: the benchmark suites, then a summary of every stage against the 20 ms budget.
# The machine is shared: numbers are medians over repetitions; compare ratios within one run.
set -euo pipefail
build_dir=$1
shift || true
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/out/bench"
mkdir -p "$out"
for b in "$build_dir"/bench/bench_*; do
  [[ -x "$b" ]] || continue
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
       --benchmark_out="$out/$name.json" --benchmark_out_format=json "$@" || echo "$name failed" >&2
done
echo "== grconv bench: end to end against the 20 ms budget (median / p99 ms)"
printf "%-12s %-8s %-9s %10s %10s %10s %10s %10s\n" isa threads channels preprocess network decode total gmac/s
# Every ISA this build and CPU can run (the program says which), scalar at C = 16 only (it is the slow
# specification, not a deployment path).
mapfile -t isas < <("$build_dir/firmware-host/grconv" bench --list-isas)
for isa in "${isas[@]}"; do
  for threads in 1 2; do
    for c in 16 32; do
      [[ $isa == scalar && $c == 32 ]] && continue
      json="$out/e2e_${isa}_${threads}_${c}.json"
      "$build_dir/firmware-host/grconv" bench --channels "$c" --isa "$isa" --threads "$threads" --frames 20 \
        --json "$json" >/dev/null 2>&1 || { echo "grconv bench --isa $isa --threads $threads --channels $c failed" >&2; continue; }
      /usr/bin/python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
m = r["median_ms"]
print(f'{r["isa"]:<12} {r["threads"]:<8} {r["channels"]:<9} {m["preprocess"]:10.2f} {m["network"]:10.2f} '
      f'{m["decode"]:10.2f} {m["total"]:10.2f} {r["gmac_per_s"]:10.1f}')
PY
    done
  done
done
