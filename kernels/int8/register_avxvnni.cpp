// Plugs the AVX-VNNI kernels into the int8 dispatch table (called once, when the CPU has the ISA).
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/simd_kernels.hpp"

namespace grconv::kernels::int8 {

void register_avxvnni_kernels(Int8Kernels& table) {
  namespace k = avxvnni;
  table.conv = {"conv_u8s8_8c__avxvnni", k::conv_packed_size, k::conv_pack, k::conv_scratch_size, k::conv_run};
  table.conv_transpose = {"conv_transpose_u8s8_8c_subpixel__avxvnni", k::conv_transpose_packed_size,
                          k::conv_transpose_pack, k::conv_transpose_scratch_size, k::conv_transpose_run};
  table.heads = {"heads_u8s8_f32_8px__avxvnni", k::heads_packed_size, k::heads_pack, k::heads_scratch_size,
                 k::heads_run};
  table.quantize_input = k::quantize_input;
  table.quantize_input_name = "quantize_input_4c__avxvnni";
}

}  // namespace grconv::kernels::int8
