// Plugs the AVX-512 VNNI kernels into the int8 dispatch table (called once, when the CPU has the ISA).
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/simd_kernels.hpp"

namespace grconv::kernels::int8 {

void register_avx512vnni_kernels(Int8Kernels& table) {
  namespace k = avx512vnni;
  table.conv = {"conv_u8s8_16c__avx512vnni", k::conv_packed_size, k::conv_pack, k::conv_scratch_size, k::conv_run};
  table.conv_transpose = {"conv_transpose_u8s8_16c_subpixel__avx512vnni", k::conv_transpose_packed_size,
                          k::conv_transpose_pack, k::conv_transpose_scratch_size, k::conv_transpose_run};
  table.heads = {"heads_u8s8_f32_16px__avx512vnni", k::heads_packed_size, k::heads_pack, k::heads_scratch_size,
                 k::heads_run};
  table.quantize_input = k::quantize_input;
  table.quantize_input_name = "quantize_input_4c__avx512vnni";
}

}  // namespace grconv::kernels::int8
