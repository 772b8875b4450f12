#!/usr/bin/env bash
# Soak: grconv-edge at its full camera rate on a replayed synthetic scene set for a bounded time, while
# this script samples its resident memory from /proc and two grconv-echo subscribers record every grasp
# array and status sample. Fails when resident memory grows after warm-up beyond a small tolerance, or when
# any published array is older (capture -> publish) than one camera period.
#   scripts/soak.sh [SECONDS]            (default 60; 600 for the 10-minute local soak)
# Environment: GRCONV_BUILD (default build/release), GRCONV_SOAK_RATE camera Hz (default 15),
#   GRCONV_SOAK_MODEL (default models/default_int8.grcv), GRCONV_SOAK_THREADS (default 1), GRCONV_SOAK_OUT (out/soak).
# Writes <out>/soak.json and prints the numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seconds=${1:-60}
build=${GRCONV_BUILD:-$root/build/release}
rate=${GRCONV_SOAK_RATE:-15}
threads=${GRCONV_SOAK_THREADS:-1}
out=${GRCONV_SOAK_OUT:-$root/out/soak}
bin=$build/firmware-host
for p in grconv grconv-edge grconv-echo; do
  [[ -x "$bin/$p" ]] || { echo "soak: $bin/$p is not built" >&2; exit 2; }
done
mkdir -p "$out"
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
# A domain of its own, above the ids the test suite leases (1..200).
export GRCONV_DDS_DOMAIN=$((201 + $$ % 30))

"$bin/grconv" synth --seed 5 --count 8 --out "$work/scenes" >/dev/null
model=${GRCONV_SOAK_MODEL:-$root/models/default_int8.grcv}
[[ -f "$model" ]] || { echo "soak: no model $model (set GRCONV_SOAK_MODEL)" >&2; exit 2; }

"$bin/grconv-echo" rt/grconv/grasps --info >"$work/grasps.jsonl" 2>"$work/echo_grasps.err" &
pids+=($!)
"$bin/grconv-echo" rt/grconv/status --info >"$work/status.jsonl" 2>"$work/echo_status.err" &
pids+=($!)
sleep 1
"$bin/grconv-edge" --source "replay:$work/scenes" --loop --model "$model" --rate "$rate" --threads "$threads" \
  --status-period 1 >"$work/edge.out" 2>"$work/edge.err" &
edge=$!
pids+=($edge)
t0=$(date +%s.%N)
: >"$work/rss.txt"
end=$(( $(date +%s) + seconds ))
while (( $(date +%s) < end )); do
  kill -0 "$edge" 2>/dev/null || { echo "soak: grconv-edge died:" >&2; tail -n 20 "$work/edge.err" >&2; exit 1; }
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$edge/status")
  echo "$(date +%s.%N) $rss" >>"$work/rss.txt"
  sleep 1
done
kill -TERM "$edge"
wait "$edge" || { echo "soak: grconv-edge exited with an error:" >&2; tail -n 20 "$work/edge.err" >&2; exit 1; }
sleep 1
cp "$work/edge.err" "$out/edge.log"

python3 - "$work" "$t0" "$seconds" "$rate" "$model" "$out/soak.json" <<'PY'
import json, sys
work, t0, seconds, rate, model, out_path = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5], sys.argv[6]
period_ms = 1000.0 / rate
warmup_s = max(5.0, 0.2 * seconds)

def pct(xs, p):  # nearest rank
    if not xs: return float("nan")
    s = sorted(xs); k = max(0, min(len(s) - 1, int(round(p / 100.0 * len(s) + 0.5)) - 1))
    return s[k]

def lines(path):
    out = []
    for l in open(path):
        try: out.append(json.loads(l))
        except ValueError: pass  # a line cut short by the signal
    return out

rss = [(float(t) - t0, int(kb)) for t, kb in (l.split() for l in open(f"{work}/rss.txt") if len(l.split()) == 2)]
after = [kb for t, kb in rss if t >= warmup_s]
if len(after) < 3: sys.exit("soak: too few memory samples after warm-up (run longer)")
base = after[0]
tol_kb = max(2048, int(0.02 * base))
growth_kb = max(after) - base
grasps = lines(f"{work}/grasps.jsonl")
status = lines(f"{work}/status.jsonl")
final = status[-1] if status else {}
ages, total, network, delivery = [], [], [], []
for g in grasps:
    stamp_ns = g["header"]["stamp"]["sec"] * 1_000_000_000 + g["header"]["stamp"]["nanosec"]
    total.append(g["latency"]["total_ms"]); network.append(g["latency"]["network_ms"])
    delivery.append((g["_reception_ns"] - stamp_ns) / 1e6)
too_old = [x for x in total if x > period_ms]
r = {
    "seconds": seconds, "camera_rate_hz": rate, "camera_period_ms": period_ms, "model": model,
    "rss_kb": {"first": rss[0][1] if rss else None, "after_warmup": base, "max_after_warmup": max(after),
               "last": after[-1], "growth_kb": growth_kb, "tolerance_kb": tol_kb, "warmup_s": warmup_s},
    "frames": {k: final.get(k) for k in ("frames_captured", "frames_published", "frames_dropped", "frames_corrupt",
                                          "frames_failed")},
    "arrays_received": len(grasps),
    "capture_to_publish_ms": {"p50": pct(total, 50), "p90": pct(total, 90), "p99": pct(total, 99), "max": max(total, default=float("nan"))},
    "network_ms": {"p50": pct(network, 50), "p99": pct(network, 99)},
    "capture_to_subscriber_ms": {"p50": pct(delivery, 50), "p99": pct(delivery, 99), "max": max(delivery, default=float("nan"))},
    "arrays_older_than_one_period": len(too_old),
    "final_status_state": final.get("state"),
}
ok = growth_kb <= tol_kb and not too_old and len(grasps) > 0
r["result"] = "pass" if ok else "fail"
json.dump(r, open(out_path, "w"), indent=2)
f = r["frames"]; c = r["capture_to_publish_ms"]; d = r["capture_to_subscriber_ms"]
print(f"soak: {seconds:.0f} s at {rate:g} Hz ({period_ms:.1f} ms period), model {model}")
print(f"  RSS {base/1024:.1f} MiB after {warmup_s:.0f} s warm-up, max {max(after)/1024:.1f} MiB, growth {growth_kb} KiB (tolerance {tol_kb} KiB)")
print(f"  frames: {f['frames_captured']} captured, {f['frames_published']} published, {f['frames_dropped']} dropped, "
      f"{f['frames_corrupt']} corrupt, {f['frames_failed']} failed; {len(grasps)} arrays received")
print(f"  capture -> publish ms: p50 {c['p50']:.1f} p90 {c['p90']:.1f} p99 {c['p99']:.1f} max {c['max']:.1f}; "
      f"network p50 {r['network_ms']['p50']:.1f}")
print(f"  capture -> subscriber ms: p50 {d['p50']:.1f} p99 {d['p99']:.1f} max {d['max']:.1f}")
print(f"  arrays older than one camera period at publish: {len(too_old)}")
print(f"soak: {r['result'].upper()} ({out_path})")
sys.exit(0 if ok else 1)
PY
