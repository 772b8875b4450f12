#pragma once
// The int8 kernel table: one group of function pointers per op kind, one table per ISA, filled once.
// The executor (model/runtime/quant/) calls kernels only through this table; semantics are in int8_ops.hpp.
//
// One kernel set per ISA: kernels/int8/conv_<isa>.cpp (compiled with that ISA's flags) defines
// `const Int8Kernels <isa>_kernels` (declared below, constant-initialised: reading it runs no ISA code), and
// dispatch.cpp lists it once in its table. That table serves the executor, the tests and the benchmarks
// (built_kernel_sets()); every set is complete (each op group with its own pack, sizes and run: a run function
// only ever sees blobs made by its own pack function). A run function may specialise on the geometry and fall
// back to a generic path for the geometries it does not cover, as long as its pack does the same. Steps for a
// new ISA or kernel: docs/kernels.md, "Adding a kernel or an ISA".
#include <cstddef>
#include <cstdint>
#include <span>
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
using HeadsRunFn = void (*)(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
                            int row_begin, int row_end, void* scratch);
using QuantizeInputFn = void (*)(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,
                                 int row_end);

// Every op's name is the symbol that runs and the tile it uses, XNNPACK style: <op>_<types>_<tile>__<isa>,
// e.g. "conv_u8s8_16c__avx512vnni" (16 output channels per vector); benchmarks print it.
struct ConvOp {
  const char* name = nullptr;  // e.g. "conv_u8s8__scalar", "conv_u8s8_16c__avx512vnni"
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

// The vector fixed point of an ISA lane by lane (out[i] = f(a[i], b[i]) as in fixed_point.hpp): what its output
// stage computes, exposed for the tests. Null in the scalar set (fixed_point.hpp is the scalar form).
struct FixedPointArrays {
  void (*srdhm)(const int32_t* a, const int32_t* b, int32_t* out, size_t n) = nullptr;
  void (*rounding_divide_by_pot)(const int32_t* x, const int32_t* exponent, int32_t* out, size_t n) = nullptr;
  void (*multiply_by_quantized_multiplier)(const int32_t* x, const int32_t* multiplier, const int32_t* shift,
                                           int32_t* out, size_t n) = nullptr;
};

struct Int8Kernels {
  Isa isa = Isa::scalar;
  ConvOp conv;            // plain convolution, any k / stride / padding (conv1-3, residual blocks)
  ConvOp conv_transpose;  // transposed convolution (conv4, conv5: 4×4 stride 2)
  HeadsOp heads;          // 4-output convolution, float out: in GR-ConvNet heads ∘ conv6, 10×10 pad 4 over conv5
  QuantizeInputFn quantize_input = nullptr;
  const char* quantize_input_name = nullptr;
  FixedPointArrays fixed_point;
};

// The kernel set of each ISA (defined in kernels/int8/int8_ref.cpp for scalar, else conv_<isa>.cpp). Only the
// sets of this build are defined; use them through built_kernel_sets() or int8_kernels().
extern const Int8Kernels scalar_kernels;
extern const Int8Kernels avx2_kernels, avxvnni_kernels, avx512vnni_kernels;
extern const Int8Kernels neon_kernels, neon_dotprod_kernels, neon_i8mm_kernels;

// Every kernel set compiled into this binary, scalar first, whether or not this CPU runs it (calling one of
// its functions needs isa_supported_by_cpu(set->isa)).
std::span<const Int8Kernels* const> built_kernel_sets();

// True when this build contains int8 kernels of its own for `isa` (a row in the table), scalar always.
bool int8_isa_registered(Isa isa);

// The kernel set for an ISA: throws std::invalid_argument (naming the reason) when the ISA was not built or
// this CPU cannot run it.
const Int8Kernels& int8_kernels(Isa isa);

// "auto" / "" → resolve_isa() (the GRCONV_ISA environment variable, else the best available), else a name.
const Int8Kernels& int8_kernels(std::string_view request);

}  // namespace grconv::kernels::int8
