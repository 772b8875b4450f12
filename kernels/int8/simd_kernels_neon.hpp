#pragma once
// Entry points of the aarch64 int8 kernels (same set as simd_kernels.hpp declares for x86): neon (plain
// Advanced SIMD: int16 widening multiplies), neon_dotprod (sdot), neon_i8mm (usmmla for the convolutions
// with ≥ 8 input channels, usdot for the rest). Defined in
// kernels/int8/conv_<isa>.cpp, plugged into the dispatch table by kernels/int8/register_<isa>.cpp; call them
// only when cpu_features() says the CPU has the extension.
#include "kernels/int8/simd_kernels.hpp"

GRCONV_DECLARE_INT8_SIMD_KERNELS(neon)
GRCONV_DECLARE_INT8_SIMD_KERNELS(neon_dotprod)
GRCONV_DECLARE_INT8_SIMD_KERNELS(neon_i8mm)

// neon_i8mm packs the heads apart from its convolutions (those may take the usmmla layout); its heads_run
// takes only blobs made by this heads_pack.
namespace grconv::kernels::int8::neon_i8mm {
size_t heads_packed_size(const ConvGeometry& g);
void heads_pack(const ConvGeometry& g, const ConvParams& p, void* packed);
size_t heads_scratch_size(const ConvGeometry& g);
}  // namespace grconv::kernels::int8::neon_i8mm
