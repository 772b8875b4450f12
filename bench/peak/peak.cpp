#include "bench/peak/peak.hpp"

#include <algorithm>
#include <chrono>

#include "bench/peak/peak_loops.hpp"

namespace grconv::bench {
namespace {

constexpr PeakLoopInfo kLoops[] = {
    {PeakLoop::vnni_zmm, "vnni_zmm", "MAC", kernels::Isa::avx512vnni},
    {PeakLoop::vnni_ymm, "vnni_ymm", "MAC", kernels::Isa::avxvnni},
    {PeakLoop::maddubs_ymm, "maddubs_ymm", "MAC", kernels::Isa::avx2},
    {PeakLoop::fma_zmm, "fma_zmm", "FLOP", kernels::Isa::avx512vnni},
    {PeakLoop::fma_ymm, "fma_ymm", "FLOP", kernels::Isa::avx2},
};

}  // namespace

std::span<const PeakLoopInfo> peak_loops() { return kLoops; }

const PeakLoopInfo& peak_loop_info(PeakLoop loop) {
  for (const auto& info : kLoops)
    if (info.loop == loop) return info;
  return kLoops[0];
}

bool peak_loop_available(PeakLoop loop) {
  const kernels::Isa isa = peak_loop_info(loop).isa;
  return kernels::isa_built(isa) && kernels::isa_supported_by_cpu(isa);
}

bool int8_peak_loop_for(kernels::Isa isa, PeakLoop& loop) {
  switch (isa) {
    case kernels::Isa::avx512vnni: loop = PeakLoop::vnni_zmm; return true;
    case kernels::Isa::avxvnni: loop = PeakLoop::vnni_ymm; return true;
    case kernels::Isa::avx2: loop = PeakLoop::maddubs_ymm; return true;
    default: return false;
  }
}

uint64_t run_peak_loop(PeakLoop loop, uint64_t blocks) {
  switch (loop) {
#if defined(__x86_64__) && GRCONV_HAVE_AVX512VNNI
    case PeakLoop::vnni_zmm: return detail::peak_vnni_zmm(blocks);
    case PeakLoop::fma_zmm: return detail::peak_fma_zmm(blocks);
#endif
#if defined(__x86_64__) && GRCONV_HAVE_AVXVNNI
    case PeakLoop::vnni_ymm: return detail::peak_vnni_ymm(blocks);
#endif
#if defined(__x86_64__) && GRCONV_HAVE_AVX2
    case PeakLoop::maddubs_ymm: return detail::peak_maddubs_ymm(blocks);
    case PeakLoop::fma_ymm: return detail::peak_fma_ymm(blocks);
#endif
    default:
      static_cast<void>(blocks);  // no loop of this kind in this build (e.g. aarch64 has no x86 loops)
      return 0;
  }
}

double measure_peak(PeakLoop loop, kernels::ThreadPool& pool, double seconds, int rounds) {
  if (!peak_loop_available(loop)) return 0;
  using clock = std::chrono::steady_clock;
  // Calibrate the block count on one thread (also warms the vector units up to their full clock).
  uint64_t blocks = 1024;
  for (;;) {
    const auto t0 = clock::now();
    run_peak_loop(loop, blocks);
    const double dt = std::chrono::duration<double>(clock::now() - t0).count();
    if (dt >= seconds / 4 || blocks > (uint64_t{1} << 40)) {
      blocks = static_cast<uint64_t>(static_cast<double>(blocks) * seconds / std::max(dt, 1e-9));
      break;
    }
    blocks *= 4;
  }
  blocks = std::max<uint64_t>(blocks, 1);
  double best = 0;
  const int threads = pool.threads();
  for (int r = 0; r < rounds; ++r) {
    std::atomic<uint64_t> ops{0};
    const auto t0 = clock::now();
    pool.parallel_for(threads,
                      [&](int, int) { ops.fetch_add(run_peak_loop(loop, blocks), std::memory_order_relaxed); });
    const double dt = std::chrono::duration<double>(clock::now() - t0).count();
    best = std::max(best, static_cast<double>(ops.load()) / dt * 1e-9);
  }
  return best;
}

}  // namespace grconv::bench
