#pragma once
// The int8 kernel table: one group of function pointers per op kind, one table per ISA, filled once.
// The executor (model/quant/) calls kernels only through this table; semantics are in int8_ops.hpp.
//
// HOW AN ISA PLUGS IN (without editing this folder's scalar files):
//   * Define `void register_<isa>_kernels(Int8Kernels& table)` (declared below) in a file named
//     kernels/int8/register_<isa>.cpp (register_avx2.cpp, register_avxvnni.cpp, register_avx512vnni.cpp,
//     register_neon.cpp, register_neon_dotprod.cpp, register_neon_i8mm.cpp). dispatch.cpp calls it when GRCONV_HAVE_<ISA> is defined (aarch64:
//     __aarch64__) AND that file exists (tested with __has_include, so the tree builds before it does;
//     after adding the file for the first time in an existing build folder, touch dispatch.cpp).
//   * It is called at most once, under a once-guard, and only when cpu_features() says the CPU can run
//     the ISA. `table` arrives as a copy of the parent table (avx2: scalar; avxvnni and avx512vnni: avx2
//     when available, else scalar; neon: scalar; neon_dotprod: neon; neon_i8mm: neon_dotprod) with `isa` already set; overwrite whole op
//     groups (packed_size + pack + scratch_size + run + name together: a run function only ever sees
//     blobs made by its own pack function). Leave a group alone to inherit the parent's.
//   * A run function may specialise on the geometry (9×9 with 4 input channels, 3×3, 4×4 s2, ...) and fall
//     back to calling the parent's functions for geometries it does not cover, as long as its pack did
//     the same.
#include <cstddef>
#include <string_view>
#include <vector>

#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {

using PackedSizeFn = size_t (*)(const ConvGeometry& g);
using PackFn = void (*)(const ConvGeometry& g, const ConvParams& params, void* packed);  // packed: 64-aligned
using ScratchSizeFn = size_t (*)(const ConvGeometry& g);
using ConvRunFn = void (*)(const ConvGeometry& g, const void* packed, const ActivationView& in,
                           const OutputStage& stage, const ActivationView& out, int row_begin, int row_end,
                           void* scratch);
using HeadsRunFn = void (*)(const ConvGeometry& g, const void* packed, const ActivationView& in,
                            const FloatPlanes& out, int row_begin, int row_end, void* scratch);
using QuantizeInputFn = void (*)(const float* input, const float* inv_scale, const ActivationView& out,
                                 int row_begin, int row_end);

struct ConvOp {
  const char* name = nullptr;  // e.g. "conv_u8s8__scalar", "conv_u8s8__avx512vnni"
  PackedSizeFn packed_size = nullptr;
  PackFn pack = nullptr;
  ScratchSizeFn scratch_size = nullptr;
  ConvRunFn run = nullptr;
};

struct HeadsOp {
  const char* name = nullptr;
  PackedSizeFn packed_size = nullptr;
  PackFn pack = nullptr;
  ScratchSizeFn scratch_size = nullptr;
  HeadsRunFn run = nullptr;
};

struct Int8Kernels {
  Isa isa = Isa::scalar;
  ConvOp conv;            // plain convolution, any k / stride / padding (conv1-3, residual blocks)
  ConvOp conv_transpose;  // transposed convolution (conv4, conv5: 4×4 stride 2)
  HeadsOp heads;          // 4-output convolution, float out: in GR-ConvNet heads ∘ conv6, 10×10 pad 4 over conv5
  QuantizeInputFn quantize_input = nullptr;
  const char* quantize_input_name = nullptr;
};

// ISA registration hooks (defined in kernels/int8/register_<isa>.cpp by the SIMD files).
void register_avx2_kernels(Int8Kernels& table);
void register_avxvnni_kernels(Int8Kernels& table);
void register_avx512vnni_kernels(Int8Kernels& table);
void register_neon_kernels(Int8Kernels& table);
void register_neon_dotprod_kernels(Int8Kernels& table);
void register_neon_i8mm_kernels(Int8Kernels& table);

// True when this build contains int8 kernels of its own for `isa` (a registration file), scalar always.
bool int8_isa_registered(Isa isa);

// The table for an ISA: throws std::invalid_argument (naming the reason) when the ISA was not built or this
// CPU cannot run it. An ISA that is built and supported but has no int8 registration file yet returns its
// parent's kernels (the op names say which ones run).
const Int8Kernels& int8_kernels(Isa isa);

// "auto" / "" → resolve_isa() (the GRCONV_ISA environment variable, else the best available), else a name.
const Int8Kernels& int8_kernels(std::string_view request);

}  // namespace grconv::kernels::int8
