#pragma once
// Entry points of the aarch64 int8 kernels (same set as simd_kernels.hpp declares for x86): neon (plain
// Advanced SIMD: int16 widening multiplies), neon_dotprod (sdot), neon_i8mm (usdot). Defined in
// kernels/int8/conv_<isa>.cpp, plugged into the dispatch table by kernels/int8/register_<isa>.cpp; call them
// only when cpu_features() says the CPU has the extension.
#include "kernels/int8/simd_kernels.hpp"

GRCONV_DECLARE_INT8_SIMD_KERNELS(neon)
GRCONV_DECLARE_INT8_SIMD_KERNELS(neon_dotprod)
GRCONV_DECLARE_INT8_SIMD_KERNELS(neon_i8mm)
