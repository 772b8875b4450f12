#pragma once
// What a tile of the SIMD engine (conv_simd_impl.hpp) is given: the epilogue it ends in (Epilogue) and its
// inputs, weights and outputs (TileArgs), filled in by the row drivers (conv_simd_rows.hpp).
#include <cstddef>
#include <cstdint>

namespace grconv::kernels::int8 {
namespace {

// ---- The tile ---------------------------------------------------------------------------------------------

enum class Epilogue { u8, u8_residual, f32_heads };

struct TileArgs {
  const uint8_t* in;        // activation bytes of pixel 0 of the tile at kernel tap (0, 0), step 0
  int64_t in_row_stride;    // bytes between kernel rows
  int64_t in_pixel_step;    // bytes between the inputs of consecutive tile pixels
  int taps;                 // kernel rows
  int steps;                // dot steps per kernel row
  const uint8_t* weights;   // block 0 of this tile, row 0, step 0
  size_t block_bytes;       // between channel blocks
  const int32_t* bias;      // [oc] of this sub-kernel, at the tile's first block
  int first_channel;        // of the tile's first block (indexes the per-channel arrays)
  int out_c;                // valid output channels of the layer
  uint8_t* out;             // output pixel 0 of the tile, channel first_channel (u8 epilogues)
  int64_t out_pixel_step;   // bytes between consecutive tile pixels in the output
  const uint8_t* residual;  // residual pixel 0, channel first_channel (u8_residual)
  int64_t residual_pixel_step;
  float* const* planes;      // heads: plane pointers at the tile's first pixel
  int64_t plane_pixel_step;  // floats between consecutive tile pixels
};

}  // namespace
}  // namespace grconv::kernels::int8
