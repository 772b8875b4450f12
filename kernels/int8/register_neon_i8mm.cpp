// Plugs the I8MM int8 kernels into the dispatch table (called once, when the CPU has the ISA). The conv names
// say both paths: usmmla (8 pixels × 8 channels per tile) from 8 input channels, usdot (4 channels) below.
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/simd_kernels_neon.hpp"

namespace grconv::kernels::int8 {

void register_neon_i8mm_kernels(Int8Kernels& table) {
  namespace k = neon_i8mm;
  table.conv = {"conv_u8s8_8x8_usmmla_4c_usdot__neon_i8mm", k::conv_packed_size, k::conv_pack,
                k::conv_scratch_size, k::conv_run};
  table.conv_transpose = {"conv_transpose_u8s8_subpixel_8x8_usmmla_4c_usdot__neon_i8mm",
                          k::conv_transpose_packed_size, k::conv_transpose_pack, k::conv_transpose_scratch_size,
                          k::conv_transpose_run};
  table.heads = {"heads_u8s8_f32_4c_usdot__neon_i8mm", k::heads_packed_size, k::heads_pack, k::heads_scratch_size,
                 k::heads_run};
  table.quantize_input = k::quantize_input;
  table.quantize_input_name = "quantize_input_4c__neon_i8mm";
}

}  // namespace grconv::kernels::int8
