#include "kernels/conv/conv_f32_ref.hpp"

#include <algorithm>

namespace grconv::kernels {

void conv2d_f32_ref(const Conv2dShape& s, const float* input, const float* weight, const float* bias, float* out) {
  const int oh = s.out_h(), ow = s.out_w();
  for (int o = 0; o < s.out_channels; ++o) {
    float* out_plane = out + int64_t(o) * oh * ow;
    std::fill(out_plane, out_plane + int64_t(oh) * ow, bias ? bias[o] : 0.0f);
    for (int i = 0; i < s.in_channels; ++i) {
      const float* in_plane = input + int64_t(i) * s.in_h * s.in_w;
      for (int ky = 0; ky < s.kernel_h; ++ky) {
        for (int kx = 0; kx < s.kernel_w; ++kx) {
          const float w = weight[((int64_t(o) * s.in_channels + i) * s.kernel_h + ky) * s.kernel_w + kx];
          // Output columns whose input column ox*stride - pad_left + kx lies inside the image.
          const int x_lo = std::max(0, (s.pad_left - kx + s.stride - 1) / s.stride);
          const int x_hi = std::min(ow, (s.in_w + s.pad_left - kx + s.stride - 1) / s.stride);
          for (int oy = 0; oy < oh; ++oy) {
            const int iy = oy * s.stride - s.pad_top + ky;
            if (iy < 0 || iy >= s.in_h) continue;
            const float* in_row = in_plane + int64_t(iy) * s.in_w - s.pad_left + kx;
            float* out_row = out_plane + int64_t(oy) * ow;
            if (s.stride == 1) {  // the same sums; a contiguous loop the compiler vectorises
              for (int ox = x_lo; ox < x_hi; ++ox) out_row[ox] += w * in_row[ox];
            } else {
              for (int ox = x_lo; ox < x_hi; ++ox) out_row[ox] += w * in_row[ox * s.stride];
            }
          }
        }
      }
    }
  }
}

void conv_transpose2d_f32_ref(const ConvTranspose2dShape& s, const float* input, const float* weight, const float* bias,
                              float* out) {
  const int oh = s.out_h(), ow = s.out_w();
  for (int o = 0; o < s.out_channels; ++o)
    std::fill(out + int64_t(o) * oh * ow, out + int64_t(o + 1) * oh * ow, bias ? bias[o] : 0.0f);
  for (int i = 0; i < s.in_channels; ++i) {
    const float* in_plane = input + int64_t(i) * s.in_h * s.in_w;
    for (int o = 0; o < s.out_channels; ++o) {
      float* out_plane = out + int64_t(o) * oh * ow;
      for (int ky = 0; ky < s.kernel; ++ky) {
        for (int kx = 0; kx < s.kernel; ++kx) {
          const float w = weight[((int64_t(i) * s.out_channels + o) * s.kernel + ky) * s.kernel + kx];
          // Input columns whose output column ix*stride - padding + kx lies inside the output.
          const int shift = s.padding - kx;  // x = ix*stride - shift
          const int ix_lo = std::max(0, shift > 0 ? (shift + s.stride - 1) / s.stride : 0);
          const int ix_hi = std::min(s.in_w, (ow + shift + s.stride - 1) / s.stride);
          for (int iy = 0; iy < s.in_h; ++iy) {
            const int y = iy * s.stride - s.padding + ky;
            if (y < 0 || y >= oh) continue;
            const float* in_row = in_plane + int64_t(iy) * s.in_w;
            float* out_row = out_plane + int64_t(y) * ow;
            if (s.stride == 1) {  // the same sums; a contiguous loop the compiler vectorises
              for (int ix = ix_lo; ix < ix_hi; ++ix) out_row[ix - shift] += w * in_row[ix];
            } else {
              for (int ix = ix_lo; ix < ix_hi; ++ix) out_row[ix * s.stride - shift] += w * in_row[ix];
            }
          }
        }
      }
    }
  }
}

}  // namespace grconv::kernels
