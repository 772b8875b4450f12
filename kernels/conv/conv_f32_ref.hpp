#pragma once
// Plain float32 reference convolutions (CHW, batch 1). The specification that every faster path is checked
// against: written for clarity, never optimised beyond loop order.
#include <cstdint>

namespace grconv::kernels {

struct Conv2dShape {
  int in_channels = 0, in_h = 0, in_w = 0;
  int out_channels = 0, kernel_h = 0, kernel_w = 0;
  int stride = 1;
  int pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
  int out_h() const { return (in_h + pad_top + pad_bottom - kernel_h) / stride + 1; }
  int out_w() const { return (in_w + pad_left + pad_right - kernel_w) / stride + 1; }
};

// Cross-correlation with zero padding: weight [out, in, kh, kw], bias [out] (may be null), out [out, oh, ow].
void conv2d_f32_ref(const Conv2dShape& s, const float* input, const float* weight, const float* bias, float* out);

struct ConvTranspose2dShape {
  int in_channels = 0, in_h = 0, in_w = 0;
  int out_channels = 0, kernel = 0, stride = 1, padding = 0, output_padding = 0;
  int out_h() const { return (in_h - 1) * stride - 2 * padding + kernel + output_padding; }
  int out_w() const { return (in_w - 1) * stride - 2 * padding + kernel + output_padding; }
};

// PyTorch ConvTranspose2d: weight [in, out, k, k]; out[o, iy*s - p + ky, ix*s - p + kx] += in[i, iy, ix] * w.
void conv_transpose2d_f32_ref(const ConvTranspose2dShape& s, const float* input, const float* weight, const float* bias,
                              float* out);

}  // namespace grconv::kernels
