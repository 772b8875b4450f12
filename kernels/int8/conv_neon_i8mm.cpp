// int8 kernels on ARMv8.6-A I8MM cores (Cortex-A510/A710/X2, Neoverse V1/N2, ...): usdot multiplies unsigned
// by signed bytes, 4 products per 32-bit lane, which is exactly the u8 activation × s8 weight step of the
// engine (the AVX-512 VNNI vpdpbusd semantics, 4 lanes wide), so nothing needs re-biasing. Compiled with
// -march=armv8.2-a+dotprod+i8mm (cmake/GrconvTargets.cmake). The matrix form (smmla) would need a 2×8 × 8×2
// blocked layout of its own and is not used.
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_kernels_neon.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonUsdot : NeonBase {
  static constexpr int kStepChannels = 4;
  static constexpr int kElemBytes = 1;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V bcast(const uint8_t* p) { return bcast_u32(p); }
  static V dot(V acc, V x, V w) { return vusdotq_s32(acc, vreinterpretq_u8_s32(x), vreinterpretq_s8_s32(w)); }
  static void widen_row(int16_t*, const uint8_t*, int64_t) {}
};

}  // namespace
}  // namespace grconv::kernels::int8

GRCONV_DEFINE_INT8_SIMD_KERNELS(neon_i8mm, NeonUsdot, simd_heads<NeonUsdot>)
