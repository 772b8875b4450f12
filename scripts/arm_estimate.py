#!/usr/bin/python3
"""Static cycle model of the aarch64 int8 kernels, and the per-layer roofline of the boards built on it.

Called by scripts/arm_estimate.sh (which builds what this reads); usable alone:
  arm_estimate.py loops   --objdump OBJDUMP --obj-dir DIR --mca LLVM_MCA [--asm-dir OUT] [--json OUT.json]
  arm_estimate.py report  --objdump ... --layers LAYERS.jsonl [--markdown OUT.md] [--json OUT.json]

1. Loops: disassembles the cross-compiled kernel objects, finds in each tile function named below the
   innermost loop (a backward branch whose body contains no other backward branch) that holds the kernel's
   multiply-accumulate instruction, and feeds that loop, as the compiler emitted it, to llvm-mca for each core.
2. Roofline: every layer of the int8 executor (bench_layer_table: the same shapes and MACs as the benchmarks)
   gets compute time = MACs / (MAC/cycle of the loop that runs it × clock × threads × outside-loop factor) and
   memory time = bytes it must move / board bandwidth; the layer takes the larger. Every figure is a STATIC
   ESTIMATE: no board was measured.
"""
import argparse
import json
import os
import re
import subprocess
import sys

# Cores of the model: llvm-mca -mcpu, and the issue limit of each multiply-accumulate instruction in MACs per
# cycle per core, from Arm's Software Optimization Guides (SOG). sdot/usdot: 16 MACs each; A76/A78/N1 issue
# two 128-bit dot products per cycle (V0, V1), A55 one. usmmla: 32 MACs, none of these cores has I8MM (the
# figure is what an A76-class core would give at the same two-per-cycle rate, for the model's sake only).
# smlal/smlal2 by element (the plain NEON path, int16): 4 MACs each, one per cycle on V0 (A76/A78/N1) and on A55.
CORES = {
    "cortex-a76": {"sdot": 32, "usdot": 32, "usmmla": 64, "smlal": 4, "dotprod": True, "i8mm": False},
    "cortex-a78": {"sdot": 32, "usdot": 32, "usmmla": 64, "smlal": 4, "dotprod": True, "i8mm": False},
    "cortex-a55": {"sdot": 16, "usdot": 16, "usmmla": 32, "smlal": 4, "dotprod": True, "i8mm": False},
    "neoverse-n1": {"sdot": 32, "usdot": 32, "usmmla": 64, "smlal": 4, "dotprod": True, "i8mm": False},
}

# MACs per instruction (int8 lanes × products; smlal/smlal2: 4 int16 products into 4 int32 lanes).
MACS = {"sdot": 16, "usdot": 16, "sudot": 16, "usmmla": 32, "smlal": 4, "smlal2": 4}

# The hot loops: (name, object, ISA, function regex on the demangled name, MAC instruction family, -mattr).
# conv_tile<T, OCB, P, E>: OCB blocks of 4 output channels × P pixels; E 0 = u8 out, 2 = float heads.
# usmmla_tile<T, CP, P, E>: CP channel pairs × P pixels (CP = 8: two 8-channel blocks).
LOOPS = [
    ("dotprod 2x7 (conv1-conv5)", "conv_neon_dotprod.cpp.o", "neon_dotprod",
     r"conv_tile<[^,]*NeonSdot, 2, 7, \(.*?Epilogue\)0>", "sdot", "+dotprod"),
    ("dotprod 1x12 (one block)", "conv_neon_dotprod.cpp.o", "neon_dotprod",
     r"conv_tile<[^,]*NeonSdot, 1, 12, \(.*?Epilogue\)2>", "sdot", "+dotprod"),
    ("dotprod tap pairs 1x10 (heads)", "conv_neon_dotprod.cpp.o", "neon_dotprod",
     r"conv_tile_tap_pairs<[^,]*NeonSdot, 10, \(.*?Epilogue\)2>", "sdot", "+dotprod"),
    ("i8mm usmmla 16x6 (conv2-conv5)", "conv_neon_i8mm.cpp.o", "neon_i8mm",
     r"usmmla_tile<[^,]*NeonUsdot, 8, 6, \(.*?Epilogue\)0>", "usmmla", "+dotprod,+i8mm"),
    ("i8mm usmmla 8x8 (8-channel tails)", "conv_neon_i8mm.cpp.o", "neon_i8mm",
     r"usmmla_tile<[^,]*NeonUsdot, 4, 8, \(.*?Epilogue\)0>", "usmmla", "+dotprod,+i8mm"),
    ("i8mm usdot 2x7 (conv1)", "conv_neon_i8mm.cpp.o", "neon_i8mm",
     r"conv_tile<[^,]*NeonUsdot, 2, 7, \(.*?Epilogue\)0>", "usdot", "+dotprod,+i8mm"),
    ("i8mm usdot 1x12 (one block)", "conv_neon_i8mm.cpp.o", "neon_i8mm",
     r"conv_tile<[^,]*NeonUsdot, 1, 12, \(.*?Epilogue\)2>", "usdot", "+dotprod,+i8mm"),
    ("i8mm usdot tap pairs 1x10 (heads)", "conv_neon_i8mm.cpp.o", "neon_i8mm",
     r"conv_tile_tap_pairs<[^,]*NeonUsdot, 10, \(.*?Epilogue\)2>", "usdot", "+dotprod,+i8mm"),
    ("neon smlal 2x8 (conv1-conv5)", "conv_neon.cpp.o", "neon",
     r"conv_tile<[^,]*NeonMull, 2, 8, \(.*?Epilogue\)0>", "smlal", ""),
    ("neon smlal 1x12 (one block)", "conv_neon.cpp.o", "neon",
     r"conv_tile<[^,]*NeonMull, 1, 12, \(.*?Epilogue\)2>", "smlal", ""),
    ("neon smlal tap pairs 1x10 (heads)", "conv_neon.cpp.o", "neon",
     r"conv_tile_tap_pairs<[^,]*NeonMull, 10, \(.*?Epilogue\)2>", "smlal", ""),
]

BRANCH = re.compile(r"^(b\.[a-z]+|b|cbz|cbnz|tbz|tbnz)$")


def disassemble(objdump, path):
    """{demangled function name: [(address, mnemonic, operands)]} of one object."""
    text = subprocess.run([objdump, "-d", "-C", "--no-show-raw-insn", path], check=True, capture_output=True,
                          text=True).stdout
    functions, current = {}, None
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if m:
            current = functions.setdefault(m.group(1), [])
            continue
        m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m and current is not None:
            ops = re.sub(r"\s*//.*$", "", m.group(3)).strip()
            current.append((int(m.group(1), 16), m.group(2), ops))
    return functions


def branch_target(mnemonic, ops):
    if not BRANCH.match(mnemonic):
        return None
    m = re.search(r"(?:^|,\s*)([0-9a-f]+)(?:\s+<.*>)?$", ops)
    return int(m.group(1), 16) if m else None


def mac_family(mnemonic):
    return {"smlal2": "smlal", "sudot": "usdot"}.get(mnemonic, mnemonic)


def innermost_loops(insns, family):
    """Straight-line bodies [target, branch] of backward branches holding `family`."""
    backs = []
    for i, (addr, mn, ops) in enumerate(insns):
        t = branch_target(mn, ops)
        if t is not None and t <= addr:
            start = next((j for j, ins in enumerate(insns) if ins[0] == t), None)
            if start is not None:
                backs.append((start, i))
    loops = []
    for start, end in backs:
        body = insns[start:end + 1]
        # Straight-line bodies only: a backward jump over code with other branches, calls or returns is not a
        # hot loop (GCC places some loop tails after the function's epilogue and jumps back).
        straight = not any(BRANCH.match(mn) or mn in ("bl", "blr", "ret") for _, mn, _ in body[:-1])
        if straight and any(mac_family(mn) == family for _, mn, _ in body):
            loops.append(body)
    return loops


def loop_asm(body):
    """The loop as llvm-mca input: its own label, branch targets replaced by it."""
    lines = ["loop:"]
    for _, mn, ops in body:
        if branch_target(mn, ops) is not None:
            ops = re.sub(r"([0-9a-f]+)(\s+<.*>)?$", "loop", ops)
        lines.append(f"  {mn} {ops}".rstrip())
    return "\n".join(lines) + "\n"


def run_mca(mca, cpu, mattr, asm, iterations=500):
    cmd = [mca, "-mtriple=aarch64", f"-mcpu={cpu}", f"-iterations={iterations}", "-resource-pressure"]
    if mattr:
        cmd.append(f"-mattr={mattr}")
    out = subprocess.run(cmd, input=asm, check=True, capture_output=True, text=True).stdout
    cycles = int(re.search(r"Total Cycles:\s+(\d+)", out).group(1))
    rthroughput = float(re.search(r"Block RThroughput:\s+([\d.]+)", out).group(1))
    # The most loaded resource per iteration (the model's bottleneck) and which scheduling model it belongs to.
    names = re.findall(r"^\[([\d.]+)\]\s+-\s+(\S+)", out, re.M)
    pressure_block = re.search(r"Resource pressure per iteration:\n(.*)\n(.*)\n", out)
    bottleneck, model = "", ""
    if names and pressure_block:
        values = [float(v) if v != "-" else 0.0 for v in pressure_block.group(2).split()]
        if len(values) == len(names):
            k = max(range(len(values)), key=lambda i: values[i])
            bottleneck = f"{names[k][1]} {values[k]:.1f}"
        model = names[0][1]
        model = re.sub(r"Unit.*$", "", model) + "Model"
    return {"cycles_per_iter": cycles / iterations, "block_rthroughput": rthroughput, "bottleneck": bottleneck,
            "sched_model": model}


def analyse_loops(objdump, obj_dir, mca, asm_dir=None):
    results = []
    cache = {}
    for name, obj, isa, pattern, family, mattr in LOOPS:
        path = os.path.join(obj_dir, obj)
        if path not in cache:
            cache[path] = disassemble(objdump, path)
        functions = [f for f in cache[path] if re.search(pattern, f)]
        if not functions:
            raise SystemExit(f"arm_estimate: no function matching {pattern} in {path}")
        loops = innermost_loops(cache[path][functions[0]], family)
        if not loops:
            raise SystemExit(f"arm_estimate: no inner loop with {family} in {functions[0][:80]}... of {path}")
        loops.sort(key=lambda b: sum(mac_family(mn) == family for _, mn, _ in b))
        body = loops[-1]  # the hot loop: the most multiply-accumulates per iteration
        asm = loop_asm(body)
        macs = sum(MACS.get(mn, 0) for _, mn, _ in body if mac_family(mn) == family)
        # A second, smaller loop is the one-step tail of the 4-step loop (kernel rows of steps % 4 ≠ 0: conv1).
        tail = loops[0] if len(loops) > 1 else None
        mix = {}
        for _, mn, _ in body:
            mix[mn] = mix.get(mn, 0) + 1
        if asm_dir:
            os.makedirs(asm_dir, exist_ok=True)
            fname = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_") + ".s"
            with open(os.path.join(asm_dir, fname), "w") as f:
                f.write(f"// {functions[0]}\n// from {path}\n{asm}")
        entry = {"loop": name, "isa": isa, "family": family, "instructions": len(body), "macs_per_iter": macs,
                 "mix": mix, "function": functions[0], "cores": {}}
        if tail is not None:
            entry["tail_macs_per_iter"] = sum(MACS.get(mn, 0) for _, mn, _ in tail if mac_family(mn) == family)
        for cpu, limits in CORES.items():
            r = run_mca(mca, cpu, mattr, asm)
            # No loop runs faster than its MAC instructions issue at the SOG rate. LLVM 14's Cortex-A55 model
            # charges the indexed 128-bit forms (sdot/sudot v.4b[i], smlal v.h[i]) half a cycle, twice that
            # rate, so there the issue limit, not llvm-mca's count, can be what binds: both are kept.
            r["mca_cycles_per_iter"] = r["cycles_per_iter"]
            r["mca_pct_of_limit"] = 100.0 * macs / r["cycles_per_iter"] / limits[family]
            r["issue_limit_binds"] = r["cycles_per_iter"] < macs / limits[family]
            r["cycles_per_iter"] = max(r["cycles_per_iter"], macs / limits[family])
            r["mac_per_cycle"] = macs / r["cycles_per_iter"]
            r["limit"] = limits[family]
            r["pct_of_limit"] = 100.0 * r["mac_per_cycle"] / limits[family]
            if tail is not None:
                tail_macs = entry["tail_macs_per_iter"]
                r["tail_cycles_per_iter"] = max(run_mca(mca, cpu, mattr, loop_asm(tail))["cycles_per_iter"],
                                                tail_macs / limits[family])
            entry["cores"][cpu] = r
        results.append(entry)
    return results


# ---- Boards -------------------------------------------------------------------------------------------------
# bandwidth_gbs: what the roofline uses (labelled); theoretical: the DRAM interface's peak.
BOARDS = [
    {"board": "Raspberry Pi 5", "core": "cortex-a76", "ghz": 2.4, "cores": 4,
     "theoretical_gbs": 17.1, "bandwidth_gbs": 9.0,
     "bandwidth_note": "LPDDR4X-4267 × 32 bit = 17.1 GB/s datasheet; 9 GB/s assumed achievable (STREAM-class "
                       "copy on a Pi 5 is commonly reported at 8–10 GB/s; not measured here)"},
    {"board": "RK3588 (A76 cluster)", "core": "cortex-a76", "ghz": 2.4, "cores": 4,
     "theoretical_gbs": 34.1, "bandwidth_gbs": 17.0,
     "bandwidth_note": "LPDDR4X-4266 × 64 bit = 34.1 GB/s datasheet (LPDDR5 boards 44 GB/s); 50 % achievable "
                       "assumed, 17 GB/s"},
    {"board": "RK3588 (A55 cluster)", "core": "cortex-a55", "ghz": 1.8, "cores": 4,
     "theoretical_gbs": 34.1, "bandwidth_gbs": 17.0, "bandwidth_note": "as above, shared"},
    {"board": "Jetson AGX Orin (A78AE)", "core": "cortex-a78", "ghz": 2.2, "cores": 12,
     "theoretical_gbs": 204.8, "bandwidth_gbs": 100.0,
     "bandwidth_note": "LPDDR5 × 256 bit = 204.8 GB/s datasheet (Orin NX: 102.4); the CPU cluster is assumed to "
                       "reach about half"},
]

# Non-network stages measured on this machine (bench_layers stage/*, 640×480 RGB-D, docs/performance.md):
# preprocess, decode in ms on 1 / 2 threads (they do not depend on C).
HOST_STAGES_MS = {1: (0.416, 0.372), 2: (0.382, 0.279)}
# Per-thread speed of this machine's Zen 5 vCPU over each core on that code (scalar and auto-vectorised
# OpenCV-style loops): an ASSUMPTION from clock × published per-clock integer performance, not measured.
HOST_SPEEDUP = {"cortex-a76": 2.0, "cortex-a78": 1.9, "cortex-a55": 5.0, "neoverse-n1": 2.0}

# Share of each layer's time spent in its inner loop (the rest: output stage, tile edges, row setup). Assumed
# from x86, where the same engine runs the whole network at 82–86 % of the measured vpdpbusd peak.
INNER_LOOP_SHARE = 0.85
# Thread scaling: rows are independent; 4·threads tasks per layer; assume 95 % per added thread (shared L3).
THREAD_EFFICIENCY = 0.95


def layer_loop(layer, isa):
    """The loop name that runs a layer under an ISA (the engine's tile choice, run_row in conv_simd_rows.hpp)."""
    heads = layer["name"] == "heads"
    if isa == "neon_dotprod":
        return "dotprod tap pairs 1x10 (heads)" if heads else "dotprod 2x7 (conv1-conv5)"
    if isa == "neon_i8mm":
        if heads:
            return "i8mm usdot tap pairs 1x10 (heads)"
        return "i8mm usmmla 16x6 (conv2-conv5)" if layer["in_c"] >= 8 else "i8mm usdot 2x7 (conv1)"
    return "neon smlal tap pairs 1x10 (heads)" if heads else "neon smlal 2x8 (conv1-conv5)"


def cs(c):
    return (c + 3) // 4 * 4


def layer_bytes(layer):
    """DRAM bytes if nothing stays in cache between layers: input, output (float maps for the heads),
    residual, weights."""
    inp = layer["in_h"] * layer["in_w"] * cs(layer["in_c"])
    out_px = layer["out_h"] * layer["out_w"]
    out = out_px * 4 * layer["out_c"] if layer["name"] == "heads" else out_px * cs(layer["out_c"])
    res = out_px * cs(layer["out_c"]) if layer["residual_add"] else 0
    weights = layer["kernel"] ** 2 * layer["in_c"] * layer["out_c"]
    return inp + out + res + weights


def layer_mac_per_cycle(layer, loop, core):
    """MACs per cycle of a layer's inner loops: a kernel row of `steps` 4-channel steps runs steps // 4
    iterations of the 4-step loop and steps % 4 of its one-step tail (the tail loop holds 1/4 of the MACs)."""
    r = loop["cores"][core]
    if "tail_cycles_per_iter" not in r:
        return r["mac_per_cycle"]
    taps = -(-layer["kernel"] // layer["stride"]) if layer["transposed"] else layer["kernel"]
    steps = taps * cs(layer["in_c"]) // 4
    quads, rest = divmod(steps, 4)
    macs = quads * loop["macs_per_iter"] + rest * loop["tail_macs_per_iter"]
    cycles = quads * r["cycles_per_iter"] + rest * r["tail_cycles_per_iter"]
    return macs / cycles


def roofline(layers, loops, board, threads, isa="neon_dotprod"):
    by_name = {l["loop"]: l for l in loops}
    scale = 1 + (threads - 1) * THREAD_EFFICIENCY
    rows = []
    for layer in layers:
        mpc = layer_mac_per_cycle(layer, by_name[layer_loop(layer, isa)], board["core"])
        compute_ms = layer["macs"] / (mpc * INNER_LOOP_SHARE * board["ghz"] * 1e9 * scale) * 1e3
        memory_ms = layer_bytes(layer) / (board["bandwidth_gbs"] * 1e9) * 1e3
        rows.append({"name": layer["name"], "macs": layer["macs"], "bytes": layer_bytes(layer),
                     "intensity": layer["macs"] / layer_bytes(layer), "compute_ms": compute_ms, "mac_per_cycle": mpc,
                     "memory_ms": memory_ms, "ms": max(compute_ms, memory_ms),
                     "bound": "compute" if compute_ms >= memory_ms else "memory"})
    return rows


def other_stages_ms(board, threads):
    pre, dec = HOST_STAGES_MS[1 if threads == 1 else 2]
    return (pre + dec) * HOST_SPEEDUP[board["core"]]


def bottleneck(r):
    if r["issue_limit_binds"]:
        return f"issue limit (llvm-mca alone: {r['mca_cycles_per_iter']:.1f} cycles, {r['mca_pct_of_limit']:.0f} %)"
    return r["bottleneck"]


def markdown(loops, layers_by_c, out):
    w = out.write
    w("<!-- written by scripts/arm_estimate.sh: STATIC ESTIMATES (llvm-mca + roofline), no board measured -->\n")
    w("### Inner loops under llvm-mca-14 (static estimate)\n\n")
    w("| loop (ISA) | instr./iter | MACs/iter | core (-mcpu) | LLVM scheduling model | cycles/iter | MAC/cycle "
      "| issue limit | % of limit | model bottleneck |\n|---|---|---|---|---|---|---|---|---|---|\n")
    for l in loops:
        for cpu, r in l["cores"].items():
            w(f"| {l['loop']} (`{l['isa']}`) | {l['instructions']} | {l['macs_per_iter']} | {cpu} | "
              f"{r['sched_model']} | {r['cycles_per_iter']:.2f} | {r['mac_per_cycle']:.1f} | {r['limit']} | "
              f"{r['pct_of_limit']:.0f} % | {bottleneck(r)} |\n")
    w("\n")
    for c, layers in layers_by_c.items():
        board = BOARDS[0]
        rows = roofline(layers, loops, board, 1)
        w(f"### Roofline per layer, C = {c}, {board['board']}, `neon_dotprod`, 1 thread (static estimate)\n\n")
        w("| layer | MMAC | loop MAC/cycle | DRAM bytes (no reuse) | MAC/byte | compute ms | memory ms | bound |\n"
          "|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            w(f"| {r['name']} | {r['macs'] / 1e6:.0f} | {r['mac_per_cycle']:.1f} | {r['bytes'] / 1e6:.2f} M | "
              f"{r['intensity']:.0f} | "
              f"{r['compute_ms']:.2f} | {r['memory_ms']:.3f} | {r['bound']} |\n")
        w("\n")
    w("### Network and end to end per board (static estimate, ms per 224 × 224 frame, `neon_dotprod`)\n\n")
    w("| board (clock) | C | threads | network ms | end to end ms | ≤ 20 ms end to end |\n|---|---|---|---|---|---|\n")
    for board in BOARDS:
        for c, layers in layers_by_c.items():
            for threads in range(1, 5):
                net = sum(r["ms"] for r in roofline(layers, loops, board, threads))
                total = net + other_stages_ms(board, threads)
                w(f"| {board['board']}, {board['cores']} × {board['core']} ({board['ghz']} GHz) | {c} | {threads} | "
                  f"{net:.1f} | {total:.1f} | {'yes' if total <= 20 else 'no'} |\n")
    w("\nBandwidths used: " + "; ".join(f"{b['board']}: {b['bandwidth_note']}" for b in BOARDS) + ".\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["loops", "report"])
    ap.add_argument("--objdump", required=True)
    ap.add_argument("--obj-dir", required=True)
    ap.add_argument("--mca", required=True)
    ap.add_argument("--asm-dir")
    ap.add_argument("--layers")
    ap.add_argument("--markdown")
    ap.add_argument("--json")
    a = ap.parse_args()
    loops = analyse_loops(a.objdump, a.obj_dir, a.mca, a.asm_dir)
    if a.mode == "loops":
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"loops": loops}, f, indent=1)
        for l in loops:
            for cpu, r in l["cores"].items():
                print(f"{l['loop']:32s} {cpu:12s} {r['sched_model']:18s} {r['cycles_per_iter']:7.2f} cyc/iter "
                      f"{l['macs_per_iter']:4d} MAC/iter {r['mac_per_cycle']:5.1f} MAC/cyc "
                      f"{r['pct_of_limit']:4.0f} % of {r['limit']}  [{bottleneck(r)}]")
        return
    if not a.layers:
        ap.error("report needs --layers")
    layers_by_c = {}
    with open(a.layers) as f:
        for line in f:
            if line.strip():
                layer = json.loads(line)
                layers_by_c.setdefault(layer["channels"], []).append(layer)
    out = open(a.markdown, "w") if a.markdown else sys.stdout
    markdown(loops, layers_by_c, out)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"loops": loops, "boards": BOARDS}, f, indent=1)


if __name__ == "__main__":
    main()
