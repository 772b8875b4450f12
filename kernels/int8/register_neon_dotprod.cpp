// Plugs the sdot int8 kernels into the dispatch table (called once, when the CPU has the ISA).
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/simd_kernels_neon.hpp"

namespace grconv::kernels::int8 {

void register_neon_dotprod_kernels(Int8Kernels& table) {
  namespace k = neon_dotprod;
  table.conv = {"conv_u8s8_4c_sdot__neon_dotprod", k::conv_packed_size, k::conv_pack, k::conv_scratch_size, k::conv_run};
  table.conv_transpose = {"conv_transpose_u8s8_4c_subpixel_sdot__neon_dotprod", k::conv_transpose_packed_size,
                          k::conv_transpose_pack, k::conv_transpose_scratch_size, k::conv_transpose_run};
  table.heads = {"heads_u8s8_f32_4c_sdot__neon_dotprod", k::conv_packed_size, k::conv_pack, k::conv_scratch_size,
                 k::heads_run};
  table.quantize_input = k::quantize_input;
  table.quantize_input_name = "quantize_input_4c__neon_dotprod";
}

}  // namespace grconv::kernels::int8
