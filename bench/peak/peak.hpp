#pragma once
// Peak-throughput microkernels (the benchmarks' and `grconv bench`'s yardstick, not part of the shipped
// kernel library): long independent chains of one instruction (vpdpbusd zmm/ymm, the AVX2
// vpmaddubsw+vpmaddwd+vpaddd triple, FMA zmm/ymm) with no loads, so the number is what the core can issue.
// Benchmarks divide every kernel's rate by these to print "% of the measured peak".
#include <cstdint>
#include <span>

#include "kernels/cpu/cpu_features.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace grconv::bench {

enum class PeakLoop {
  vnni_zmm,     // AVX-512 VNNI vpdpbusd zmm: 64 u8×s8 MACs per instruction
  vnni_ymm,     // AVX-VNNI vpdpbusd ymm: 32 MACs
  maddubs_ymm,  // AVX2 vpmaddubsw + vpmaddwd + vpaddd: 32 MACs per triple
  fma_zmm,      // AVX-512F vfmadd231ps zmm: 32 FLOPs
  fma_ymm,      // FMA vfmadd231ps ymm: 16 FLOPs
};

struct PeakLoopInfo {
  PeakLoop loop;
  const char* name;  // "vnni_zmm", ...
  const char* unit;  // "MAC" (int8 multiply-accumulates) or "FLOP" (an FMA counts 2)
  kernels::Isa isa;  // the kernel family whose translation unit holds it
};

std::span<const PeakLoopInfo> peak_loops();
const PeakLoopInfo& peak_loop_info(PeakLoop loop);
bool peak_loop_available(PeakLoop loop);  // built and this CPU runs it

// The int8 MAC loop an ISA's convolution kernels are built from (scalar has none: returns false).
bool int8_peak_loop_for(kernels::Isa isa, PeakLoop& loop);

// Runs the loop `blocks` times on the calling thread; returns the operations done (MACs or FLOPs).
// Precondition: peak_loop_available(loop).
uint64_t run_peak_loop(PeakLoop loop, uint64_t blocks);

// Giga-operations per second with pool.threads() threads each running the loop for about `seconds`
// (best of `rounds` rounds, so a shared machine's hiccups do not lower the peak).
double measure_peak(PeakLoop loop, kernels::ThreadPool& pool, double seconds = 0.02, int rounds = 3);

}  // namespace grconv::bench
