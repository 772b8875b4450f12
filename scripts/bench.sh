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
model="$root/models/default_int8.grcv"
echo "== grconv bench: end to end against the 20 ms budget (median / p99 ms)"
printf "%-12s %-8s %-9s %10s %10s %10s %10s %10s\n" isa threads channels preprocess network decode total gmac/s
for isa in scalar avx2 avxvnni avx512vnni; do
  for threads in 1 2; do
    for c in 16 32; do
      [[ $isa == scalar && $c == 32 ]] && continue
      json="$out/e2e_${isa}_${threads}_${c}.json"
      if report=$("$build_dir/firmware-host/grconv" bench --channels "$c" --isa "$isa" --threads "$threads" \
           --frames 20 --json "$json" 2>/dev/null); then
        # The stage rows of grconv bench's report (name, median, p99) and its GMAC/s line.
        awk -v isa="$isa" -v t="$threads" -v c="$c" '
          $1 == "preprocess" || $1 == "network" || $1 == "decode" || $1 == "total" { if (NF == 3) m[$1] = $2 }
          / GMAC\/s = / { for (i = NF - 1; i >= 1; --i) if ($(i + 1) == "GMAC/s" && $(i + 2) == "=") g = $i }
          END { printf "%-12s %-8s %-9s %10.2f %10.2f %10.2f %10.2f %10.1f\n", isa, t, c, m["preprocess"],
                m["network"], m["decode"], m["total"], g }' <<<"$report"
      fi
    done
  done
done
