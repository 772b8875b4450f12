// Plugs the AVX2 kernels into the int8 dispatch table (called once, when the CPU has the ISA).
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/simd_kernels.hpp"

namespace grconv::kernels::int8 {

void register_avx2_kernels(Int8Kernels& table) {
  namespace k = avx2;
  table.conv = {"conv_u8s8_8c__avx2", k::conv_packed_size, k::conv_pack, k::conv_scratch_size, k::conv_run};
  table.conv_transpose = {"conv_transpose_u8s8_8c_subpixel__avx2", k::conv_transpose_packed_size,
                          k::conv_transpose_pack, k::conv_transpose_scratch_size, k::conv_transpose_run};
  table.heads = {"heads_u8s8_f32_8px__avx2", k::heads_packed_size, k::heads_pack, k::heads_scratch_size,
                 k::heads_run};
  table.quantize_input = k::quantize_input;
  table.quantize_input_name = "quantize_input_4c__avx2";
}

}  // namespace grconv::kernels::int8
