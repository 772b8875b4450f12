// Scalar reference of every int8 op (semantics: int8_ops.hpp), and the scalar kernel set. Written as the
// specification: plain int32 loops, one output pixel at a time (the taps of a kernel row are contiguous in
// memory). Speed belongs in the ISA kernel sets, never here.
#include <algorithm>
#include <cstring>

#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

constexpr int kMaxKernel = 16;
constexpr int kMaxStride = 4;
constexpr int kMaxSize = 16384;

size_t round_up_64(size_t n) { return (n + 63) / 64 * 64; }

// Views into a reference-packed blob (layout in int8_ops.hpp).
struct RefPacked {
  const int8_t* weights;
  const int32_t* bias;
  const int32_t* multiplier;
  const int32_t* shift;
  const float* output_scale;
  int tap_stride;  // channel_stride(in_c): int8 weights per (o, ky, kx)

  RefPacked(const ConvGeometry& g, const void* packed) {
    const auto* base = static_cast<const uint8_t*>(packed);
    tap_stride = channel_stride(g.in_c);
    const size_t weight_bytes = round_up_64(size_t(g.out_c) * g.kernel * g.kernel * tap_stride);
    weights = reinterpret_cast<const int8_t*>(base);
    bias = reinterpret_cast<const int32_t*>(base + weight_bytes);
    multiplier = bias + g.out_c;
    shift = multiplier + g.out_c;
    output_scale = reinterpret_cast<const float*>(shift + g.out_c);
  }
  const int8_t* tap(int o, int ky, int kx, int k) const {
    return weights + ((int64_t(o) * k + ky) * k + kx) * tap_stride;
  }
};

// Σ (x[j] − zero_point) · w[j] over n contiguous bytes (exact in int32: int8_ops.hpp bounds every sum).
int32_t dot_u8s8(const uint8_t* x, const int8_t* w, int n, int32_t zero_point) {
  int32_t sum = 0;
  for (int j = 0; j < n; ++j) sum += (int32_t(x[j]) - zero_point) * int32_t(w[j]);
  return sum;
}

// Accumulators of one output pixel of a plain convolution, all output channels.
void conv_pixel_acc(const ConvGeometry& g, const RefPacked& p, const ActivationView& in, int oy, int ox, int32_t* acc) {
  const int k = g.kernel;
  const int iy0 = oy * g.stride - g.pad_top, ix0 = ox * g.stride - g.pad_left;
  // Taps inside the input; the others see the zero point and contribute nothing.
  const int ky_lo = std::max(0, -iy0), ky_hi = std::min(k, g.in_h - iy0);
  const int kx_lo = std::max(0, -ix0), kx_hi = std::min(k, g.in_w - ix0);
  const int run = (kx_hi - kx_lo) * p.tap_stride;  // a kernel row's taps are adjacent pixels: contiguous
  for (int o = 0; o < g.out_c; ++o) {
    int32_t a = p.bias[o];
    for (int ky = ky_lo; ky < ky_hi; ++ky)
      a += dot_u8s8(in.pixel(iy0 + ky, ix0 + kx_lo), p.tap(o, ky, kx_lo, k), run, in.zero_point);
    acc[o] = a;
  }
}

void write_pixel(const ConvGeometry& g, const RefPacked& p, const OutputStage& stage, const ActivationView& out, int oy,
                 int ox, const int32_t* acc) {
  uint8_t* dst = out.pixel(oy, ox);
  if (stage.residual) {
    const uint8_t* r = stage.residual->pixel(oy, ox);
    for (int o = 0; o < g.out_c; ++o) dst[o] = output_stage_residual(acc[o], p.multiplier[o], p.shift[o], r[o], stage);
  } else {
    for (int o = 0; o < g.out_c; ++o) dst[o] = output_stage(acc[o], p.multiplier[o], p.shift[o], stage);
  }
}

// Transposed convolution, gather form: the taps (ky, iy) with iy·s − pad + ky == oy, iy inside the input.
int transposed_taps(int o_pos, int pad, int stride, int kernel, int in_size, int* k_of, int* i_of) {
  int n = 0;
  for (int kk = 0; kk < kernel; ++kk) {
    const int num = o_pos + pad - kk;
    if (num < 0 || num % stride != 0) continue;
    const int i = num / stride;
    if (i >= in_size) continue;
    k_of[n] = kk;
    i_of[n] = i;
    ++n;
  }
  return n;
}

}  // namespace

int input_halo(const ConvGeometry& g, bool transposed) {
  const int k = g.kernel, s = g.stride;
  if (!transposed) {
    const int bottom = (g.out_h - 1) * s - g.pad_top + k - g.in_h;
    const int right = (g.out_w - 1) * s - g.pad_left + k - g.in_w;
    return std::max({0, g.pad_top, g.pad_left, bottom, right});
  }
  // Sub-pixel form: output o reads inputs floor((o + pad) / s) − j, j ∈ [0, ceil(k / s)).
  const int taps = (k + s - 1) / s;
  const int top = -(g.pad_top / s - (taps - 1)), left = -(g.pad_left / s - (taps - 1));
  const int bottom = (g.out_h - 1 + g.pad_top) / s - (g.in_h - 1);
  const int right = (g.out_w - 1 + g.pad_left) / s - (g.in_w - 1);
  return std::max({0, top, left, bottom, right});
}

const char* check_geometry(const ConvGeometry& g, bool transposed) {
  if (g.in_h < 1 || g.in_w < 1 || g.out_h < 1 || g.out_w < 1 || g.in_h > kMaxSize || g.in_w > kMaxSize ||
      g.out_h > kMaxSize || g.out_w > kMaxSize)
    return "image size out of range";
  if (g.in_c < 1 || g.out_c < 1 || g.in_c > kMaxChannels || g.out_c > kMaxChannels) return "channel count out of range";
  if (g.kernel < 1 || g.kernel > kMaxKernel) return "kernel size out of range";
  if (g.stride < 1 || g.stride > kMaxStride) return "stride out of range";
  if (g.pad_top < 0 || g.pad_left < 0 || g.pad_top >= g.kernel || g.pad_left >= g.kernel) return "padding out of range";
  if (!transposed) {
    const int bottom = (g.out_h - 1) * g.stride + g.kernel - g.in_h - g.pad_top;
    const int right = (g.out_w - 1) * g.stride + g.kernel - g.in_w - g.pad_left;
    if (bottom < -(g.stride - 1) || bottom >= g.kernel || right < -(g.stride - 1) || right >= g.kernel)
      return "output size does not match input size, kernel, stride and padding";
  } else {
    const int extra_h = g.out_h - ((g.in_h - 1) * g.stride - 2 * g.pad_top + g.kernel);
    const int extra_w = g.out_w - ((g.in_w - 1) * g.stride - 2 * g.pad_left + g.kernel);
    if (extra_h < 0 || extra_h >= g.stride || extra_w < 0 || extra_w >= g.stride)
      return "transposed output size does not match input size, kernel, stride, padding (output_padding < stride)";
  }
  return "";
}

size_t ref_packed_size(const ConvGeometry& g) {
  const size_t weight_bytes = round_up_64(size_t(g.out_c) * g.kernel * g.kernel * channel_stride(g.in_c));
  return weight_bytes + size_t(g.out_c) * (3 * sizeof(int32_t) + sizeof(float));
}

void ref_pack(const ConvGeometry& g, const ConvParams& params, void* packed) {
  std::memset(packed, 0, ref_packed_size(g));
  auto* base = static_cast<uint8_t*>(packed);
  const int cs = channel_stride(g.in_c), k = g.kernel;
  auto* w = reinterpret_cast<int8_t*>(base);
  for (int o = 0; o < g.out_c; ++o)
    for (int t = 0; t < k * k; ++t)
      std::memcpy(w + (int64_t(o) * k * k + t) * cs, params.weights + (int64_t(o) * k * k + t) * g.in_c,
                  size_t(g.in_c));
  const RefPacked p(g, packed);
  auto* bias = const_cast<int32_t*>(p.bias);
  auto* mult = const_cast<int32_t*>(p.multiplier);
  auto* shift = const_cast<int32_t*>(p.shift);
  auto* scale = const_cast<float*>(p.output_scale);
  for (int o = 0; o < g.out_c; ++o) {
    bias[o] = params.bias ? params.bias[o] : 0;
    mult[o] = params.multiplier ? params.multiplier[o] : 0;
    shift[o] = params.shift ? params.shift[o] : 0;
    scale[o] = params.output_scale ? params.output_scale[o] : 0.0f;
  }
}

size_t ref_scratch_size(const ConvGeometry&) { return 0; }

void conv_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
              const ActivationView& out, int row_begin, int row_end, void*) {
  const RefPacked p(g, packed);
  int32_t acc[kMaxChannels];
  for (int oy = row_begin; oy < row_end; ++oy)
    for (int ox = 0; ox < g.out_w; ++ox) {
      conv_pixel_acc(g, p, in, oy, ox, acc);
      write_pixel(g, p, stage, out, oy, ox, acc);
    }
}

void conv_transpose_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
                        const ActivationView& out, int row_begin, int row_end, void*) {
  const RefPacked p(g, packed);
  const int k = g.kernel;
  int32_t acc[kMaxChannels];
  int ky_of[kMaxKernel], iy_of[kMaxKernel], kx_of[kMaxKernel], ix_of[kMaxKernel];
  for (int oy = row_begin; oy < row_end; ++oy) {
    const int ny = transposed_taps(oy, g.pad_top, g.stride, k, g.in_h, ky_of, iy_of);
    for (int ox = 0; ox < g.out_w; ++ox) {
      const int nx = transposed_taps(ox, g.pad_left, g.stride, k, g.in_w, kx_of, ix_of);
      for (int o = 0; o < g.out_c; ++o) {
        int32_t a = p.bias[o];
        for (int ty = 0; ty < ny; ++ty)
          for (int tx = 0; tx < nx; ++tx)
            a += dot_u8s8(in.pixel(iy_of[ty], ix_of[tx]), p.tap(o, ky_of[ty], kx_of[tx], k), p.tap_stride,
                          in.zero_point);
        acc[o] = a;
      }
      write_pixel(g, p, stage, out, oy, ox, acc);
    }
  }
}

void heads_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
               int row_begin, int row_end, void*) {
  const RefPacked p(g, packed);
  int32_t acc[kMaxChannels];
  for (int oy = row_begin; oy < row_end; ++oy)
    for (int ox = 0; ox < g.out_w; ++ox) {
      conv_pixel_acc(g, p, in, oy, ox, acc);
      for (int o = 0; o < g.out_c; ++o)
        out.planes[o][int64_t(oy) * out.row_stride + ox] = float(acc[o]) * p.output_scale[o];
    }
}

void quantize_input_ref(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,
                        int row_end) {
  const int64_t plane = int64_t(out.h) * out.w;
  for (int y = row_begin; y < row_end; ++y)
    for (int x = 0; x < out.w; ++x) {
      uint8_t* dst = out.pixel(y, x);
      for (int c = 0; c < out.c; ++c)
        dst[c] = quantize_input_value(input[c * plane + int64_t(y) * out.w + x], inv_scale[c], out.zero_point);
    }
}

constinit const Int8Kernels scalar_kernels = {
    .isa = Isa::scalar,
    .conv = {"conv_u8s8__scalar", ref_packed_size, ref_pack, ref_scratch_size, conv_ref},
    .conv_transpose = {"conv_transpose_u8s8__scalar", ref_packed_size, ref_pack, ref_scratch_size, conv_transpose_ref},
    .heads = {"heads_u8s8_f32__scalar", ref_packed_size, ref_pack, ref_scratch_size, heads_ref},
    .quantize_input = quantize_input_ref,
    .quantize_input_name = "quantize_input__scalar",
    .fixed_point = {},
};

}  // namespace grconv::kernels::int8
