// The scalar int8 reference kernels: hand-computed small cases, exact agreement with the float reference on
// integer-valued data, agreement within one quantization step with a float convolution of the dequantized
// values, row-split invariance, and the geometry helpers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "int8_test_util.hpp"
#include "kernels/conv/conv_f32_ref.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace k8 = grconv::kernels::int8;
using grconv::testing::AlignedBlob;
using grconv::testing::OwnedActivation;

namespace {

// A layer's quantized parameters in the layout the quantizer produces (OHWI weights).
struct LayerData {
  k8::ConvGeometry g;
  std::vector<int8_t> w;
  std::vector<int32_t> bias, mult, shift;
  std::vector<float> out_scale;
  AlignedBlob packed{64};

  void pack(int32_t input_zero_point) {
    k8::ConvParams p;
    p.weights = w.data();
    p.bias = bias.data();
    p.multiplier = mult.empty() ? nullptr : mult.data();
    p.shift = shift.empty() ? nullptr : shift.data();
    p.output_scale = out_scale.empty() ? nullptr : out_scale.data();
    p.input_zero_point = input_zero_point;
    packed = AlignedBlob(k8::ref_packed_size(g));
    k8::ref_pack(g, p, packed.get());
  }
  void set_multiplier(double m) {
    k8::QuantizedMultiplier q;
    ASSERT_TRUE(k8::quantize_multiplier(m, q));
    mult.assign(size_t(g.out_c), q.multiplier);
    shift.assign(size_t(g.out_c), q.shift);
  }
};

k8::ConvGeometry conv_geometry(int in_h, int in_w, int in_c, int out_c, int k, int s, int p) {
  k8::ConvGeometry g;
  g.in_h = in_h, g.in_w = in_w, g.in_c = in_c, g.out_c = out_c, g.kernel = k, g.stride = s;
  g.pad_top = g.pad_left = p;
  g.out_h = (in_h + 2 * p - k) / s + 1;
  g.out_w = (in_w + 2 * p - k) / s + 1;
  return g;
}

k8::ConvGeometry transposed_geometry(int in_h, int in_w, int in_c, int out_c, int k, int s, int p, int op) {
  k8::ConvGeometry g;
  g.in_h = in_h, g.in_w = in_w, g.in_c = in_c, g.out_c = out_c, g.kernel = k, g.stride = s;
  g.pad_top = g.pad_left = p;
  g.out_h = (in_h - 1) * s - 2 * p + k + op;
  g.out_w = (in_w - 1) * s - 2 * p + k + op;
  return g;
}

k8::OutputStage plain_stage(int32_t zp, bool relu = false) {
  k8::OutputStage s;
  s.zero_point = zp;
  s.clamp_min = relu ? zp : 0;
  return s;
}

}  // namespace

TEST(Int8Ref, Conv3x3PaddedHandComputed) {
  LayerData l;
  l.g = conv_geometry(3, 3, 1, 1, 3, 1, 1);
  l.w.assign(9, 1);
  l.bias = {0};
  l.set_multiplier(1.0);
  l.pack(0);
  OwnedActivation in(3, 3, 1, 1, 0), out(3, 3, 1, 0, 0);
  for (int i = 0; i < 9; ++i) in.at(i / 3, i % 3, 0) = uint8_t(i + 1);
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(0), out.view, 0, 3, nullptr);
  // Sums of the 3×3 neighbourhoods of [[1,2,3],[4,5,6],[7,8,9]] with zero padding.
  const std::vector<uint8_t> expected = {12, 21, 16, 27, 45, 33, 24, 39, 28};
  EXPECT_EQ(out.interior(), expected);
}

TEST(Int8Ref, InputZeroPointPadsWithZeroRealValue) {
  // Same data shifted by the zero point 10: padding is the zero point, so the result is unchanged.
  LayerData l;
  l.g = conv_geometry(3, 3, 1, 1, 3, 1, 1);
  l.w.assign(9, 1);
  l.bias = {0};
  l.set_multiplier(1.0);
  l.pack(10);
  OwnedActivation in(3, 3, 1, 1, 10), out(3, 3, 1, 0, 0);
  for (int i = 0; i < 9; ++i) in.at(i / 3, i % 3, 0) = uint8_t(i + 11);
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(0), out.view, 0, 3, nullptr);
  const std::vector<uint8_t> expected = {12, 21, 16, 27, 45, 33, 24, 39, 28};
  EXPECT_EQ(out.interior(), expected);
}

TEST(Int8Ref, RequantizeRoundsHalfAwayAndReluClamps) {
  // Two output channels on one 1×1 pixel with 2 input channels: acc = bias + Σ (x − zp)·w.
  LayerData l;
  l.g = conv_geometry(1, 1, 2, 2, 1, 1, 0);
  l.w = {3, 2, -3, -2};  // channel 0: 3·x0 + 2·x1; channel 1: the negation
  l.bias = {1, 0};
  l.set_multiplier(0.5);
  l.pack(0);
  OwnedActivation in(1, 1, 2, 0, 0), out(1, 1, 2, 0, 3);
  in.at(0, 0, 0) = 10, in.at(0, 0, 1) = 7;  // acc0 = 1 + 30 + 14 = 45 → 22.5 → 23; acc1 = −44 → −22
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(3, /*relu=*/false), out.view, 0, 1, nullptr);
  EXPECT_EQ(out.at(0, 0, 0), 26);  // 23 + zero point 3
  EXPECT_EQ(out.at(0, 0, 1), 0);   // −22 + 3 clamps at 0
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(3, /*relu=*/true), out.view, 0, 1, nullptr);
  EXPECT_EQ(out.at(0, 0, 1), 3);               // ReLU: clamp at the zero point
  in.at(0, 0, 0) = 255, in.at(0, 0, 1) = 255;  // acc0 = 1276 → 638: saturates at 255
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(3), out.view, 0, 1, nullptr);
  EXPECT_EQ(out.at(0, 0, 0), 255);
}

TEST(Int8Ref, Stride2Kernel2HandComputed) {
  LayerData l;
  l.g = conv_geometry(4, 4, 1, 1, 2, 2, 0);
  l.w = {1, 2, 3, 4};  // [ky][kx]
  l.bias = {-5};
  l.set_multiplier(1.0);
  l.pack(0);
  OwnedActivation in(4, 4, 1, 0, 0), out(2, 2, 1, 0, 0);
  for (int i = 0; i < 16; ++i) in.at(i / 4, i % 4, 0) = uint8_t(i);
  k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(0), out.view, 0, 2, nullptr);
  // out(0,0) = 0·1 + 1·2 + 4·3 + 5·4 − 5 = 29; (0,1) = 2 + 6 + 18 + 28 − 5 = 49; (1,0) = 8+18+36+52−5 = 109;
  // (1,1) = 10 + 22 + 42 + 60 − 5 = 129.
  EXPECT_EQ(out.interior(), (std::vector<uint8_t>{29, 49, 109, 129}));
}

TEST(Int8Ref, TransposedStride2HandComputed) {
  // k = s = 2, no padding: every input pixel stamps x·w onto its own 2×2 output block.
  LayerData l;
  l.g = transposed_geometry(2, 2, 1, 1, 2, 2, 0, 0);
  l.w = {1, 2, 3, 4};
  l.bias = {0};
  l.set_multiplier(1.0);
  l.pack(0);
  OwnedActivation in(2, 2, 1, 1, 0), out(4, 4, 1, 0, 0);
  in.at(0, 0, 0) = 1, in.at(0, 1, 0) = 2, in.at(1, 0, 0) = 3, in.at(1, 1, 0) = 4;
  k8::conv_transpose_ref(l.g, l.packed.get(), in.view, plain_stage(0), out.view, 0, 4, nullptr);
  const std::vector<uint8_t> expected = {1, 2, 2, 4, 3, 4, 6, 8, 3, 6, 4, 8, 9, 12, 12, 16};
  EXPECT_EQ(out.interior(), expected);
}

TEST(Int8Ref, FusedResidualHandComputed) {
  // acc 100 at real multiplier 0.5 (×2^8 fine bits) + residual (20 − 10) at ratio 1 (×2^8) → (12800 + 2560)/256 = 60.
  LayerData l;
  l.g = conv_geometry(1, 1, 1, 1, 1, 1, 0);
  l.w = {1};
  l.bias = {0};
  l.set_multiplier(0.5 * 256);
  l.pack(0);
  OwnedActivation in(1, 1, 1, 0, 0), res(1, 1, 1, 0, 10), out(1, 1, 1, 0, 5);
  in.at(0, 0, 0) = 100;
  res.at(0, 0, 0) = 20;
  k8::QuantizedMultiplier rq;
  ASSERT_TRUE(k8::quantize_multiplier(256.0, rq));
  k8::OutputStage stage = plain_stage(5);
  stage.residual = &res.view;
  stage.residual_multiplier = rq.multiplier, stage.residual_shift = rq.shift;
  k8::conv_ref(l.g, l.packed.get(), in.view, stage, out.view, 0, 1, nullptr);
  EXPECT_EQ(out.at(0, 0, 0), 65);
  // One rounding of the sum: 50.3 + 10.3 rounds to 61 (two separate roundings would give 50 + 10 = 60).
  k8::QuantizedMultiplier m;
  ASSERT_TRUE(k8::quantize_multiplier(0.503 * 256, m));
  l.mult = {m.multiplier}, l.shift = {m.shift};
  l.pack(0);
  ASSERT_TRUE(k8::quantize_multiplier(1.03 * 256, rq));
  stage.residual_multiplier = rq.multiplier, stage.residual_shift = rq.shift;
  k8::conv_ref(l.g, l.packed.get(), in.view, stage, out.view, 0, 1, nullptr);
  EXPECT_EQ(out.at(0, 0, 0), 61 + 5);
}

TEST(Int8Ref, HeadsDequantizeToFloat) {
  LayerData l;
  l.g = conv_geometry(3, 3, 2, 4, 2, 1, 0);
  l.w.assign(size_t(4 * 2 * 2 * 2), 0);
  for (int o = 0; o < 4; ++o) l.w[size_t(o * 8)] = int8_t(o + 1);  // tap (0,0), channel 0
  l.bias = {0, 10, -10, 5};
  l.out_scale = {0.5f, 0.25f, 1.0f, 0.125f};
  l.pack(7);
  OwnedActivation in(3, 3, 2, 0, 7);
  for (int i = 0; i < 9; ++i) in.at(i / 3, i % 3, 0) = uint8_t(7 + i);  // real values 0..8
  std::vector<float> maps(4 * 4, -1.0f);
  k8::FloatPlanes planes;
  for (int o = 0; o < 4; ++o) planes.planes[o] = maps.data() + o * 4;
  planes.row_stride = 2;
  k8::heads_ref(l.g, l.packed.get(), in.view, planes, 0, 2, nullptr);
  // Output (1, 1) reads input (1, 1) = 4 at tap (0, 0).
  EXPECT_EQ(maps[0 * 4 + 3], float(1 * 4 + 0) * 0.5f);
  EXPECT_EQ(maps[1 * 4 + 3], float(2 * 4 + 10) * 0.25f);
  EXPECT_EQ(maps[2 * 4 + 3], float(3 * 4 - 10) * 1.0f);
  EXPECT_EQ(maps[3 * 4 + 3], float(4 * 4 + 5) * 0.125f);
  EXPECT_EQ(maps[0 * 4 + 1], float(1 * 1) * 0.5f);  // output (0, 1) reads input (0, 1) = 1
}

TEST(Int8Ref, QuantizeInputRoundsHalfToEvenAndClamps) {
  const int h = 1, w = 6, c = 1;
  const std::vector<float> x = {0.5f, 1.5f, -0.5f, 2.5f, 1000.0f, -1000.0f};
  const float inv = 1.0f;
  OwnedActivation out(h, w, c, 0, 128);
  k8::quantize_input_ref(x.data(), &inv, out.view, 0, 1);
  EXPECT_EQ(out.interior(), (std::vector<uint8_t>{128, 130, 128, 130, 255, 0}));
  // Three channels padded to four: the pad channel is left alone (the executor keeps it at the zero point).
  OwnedActivation rgb(1, 2, 3, 0, 128);
  const std::vector<float> planes = {0.1f, 0.2f, -0.1f, -0.2f, 0.3f, 0.4f};  // CHW
  const std::vector<float> scales = {0.01f, 0.02f, 0.1f};
  std::vector<float> inv3;
  for (float s : scales) inv3.push_back(1.0f / s);
  k8::quantize_input_ref(planes.data(), inv3.data(), rgb.view, 0, 1);
  EXPECT_EQ(rgb.at(0, 0, 0), 138);
  EXPECT_EQ(rgb.at(0, 1, 0), 148);
  EXPECT_EQ(rgb.at(0, 0, 1), 123);
  EXPECT_EQ(rgb.at(0, 1, 1), 118);
  EXPECT_EQ(rgb.at(0, 0, 2), 131);
  EXPECT_EQ(rgb.at(0, 1, 2), 132);
  EXPECT_EQ(rgb.view.pixel(0, 0)[3], 128);
}

namespace {

struct Case {
  bool transposed;
  int in_h, in_w, in_c, out_c, k, s, p, op;
};

// Runs a random quantized layer and checks every output against round(float conv of the dequantized values /
// output scale) + zero point: at most one quantization step apart. Integer-valued scales of 1 must be exact.
void check_against_float(const Case& c, uint32_t seed) {
  std::mt19937 rng(seed);
  LayerData l;
  l.g = c.transposed ? transposed_geometry(c.in_h, c.in_w, c.in_c, c.out_c, c.k, c.s, c.p, c.op)
                     : conv_geometry(c.in_h, c.in_w, c.in_c, c.out_c, c.k, c.s, c.p);
  ASSERT_STREQ(k8::check_geometry(l.g, c.transposed), "");
  const int taps = c.k * c.k * c.in_c;
  std::uniform_int_distribution<int> wd(-127, 127), zd(0, 255), bd(-3000, 3000);
  l.w.resize(size_t(c.out_c * taps));
  for (auto& v : l.w) v = int8_t(wd(rng));
  l.bias.resize(size_t(c.out_c));
  for (auto& v : l.bias) v = bd(rng);
  const double s_x = 0.02, s_y = 0.05 * std::sqrt(double(taps));
  std::vector<double> s_w(size_t(c.out_c));
  for (int o = 0; o < c.out_c; ++o) {
    s_w[size_t(o)] = 0.001 * (1 + o % 5);
    k8::QuantizedMultiplier q;
    ASSERT_TRUE(k8::quantize_multiplier(s_x * s_w[size_t(o)] / s_y, q));
    l.mult.push_back(q.multiplier);
    l.shift.push_back(q.shift);
  }
  const int32_t zx = zd(rng), zy = zd(rng);
  l.pack(zx);
  const int halo = k8::input_halo(l.g, c.transposed);
  OwnedActivation in(c.in_h, c.in_w, c.in_c, halo, zx), out(l.g.out_h, l.g.out_w, c.out_c, 0, zy);
  in.fill_random(rng);
  if (c.transposed)
    k8::conv_transpose_ref(l.g, l.packed.get(), in.view, plain_stage(zy), out.view, 0, l.g.out_h, nullptr);
  else k8::conv_ref(l.g, l.packed.get(), in.view, plain_stage(zy), out.view, 0, l.g.out_h, nullptr);

  // Float reference on dequantized values (CHW), PyTorch weight layouts.
  std::vector<float> xf(size_t(c.in_c * c.in_h * c.in_w));
  for (int ch = 0; ch < c.in_c; ++ch)
    for (int y = 0; y < c.in_h; ++y)
      for (int x = 0; x < c.in_w; ++x) xf[(size_t(ch) * c.in_h + y) * c.in_w + x] = float(s_x * (in.at(y, x, ch) - zx));
  std::vector<float> wf(l.w.size()), bf(size_t(c.out_c));
  for (int o = 0; o < c.out_c; ++o) {
    bf[size_t(o)] = float(s_x * s_w[size_t(o)] * l.bias[size_t(o)]);
    for (int ky = 0; ky < c.k; ++ky)
      for (int kx = 0; kx < c.k; ++kx)
        for (int i = 0; i < c.in_c; ++i) {
          const float v = float(s_w[size_t(o)] * l.w[((size_t(o) * c.k + ky) * c.k + kx) * c.in_c + i]);
          const size_t dst = c.transposed ? ((size_t(i) * c.out_c + o) * c.k + ky) * c.k + kx
                                          : ((size_t(o) * c.in_c + i) * c.k + ky) * c.k + kx;
          wf[dst] = v;
        }
  }
  std::vector<float> yf(size_t(c.out_c) * l.g.out_h * l.g.out_w);
  if (c.transposed) {
    grconv::kernels::ConvTranspose2dShape s;
    s.in_channels = c.in_c, s.in_h = c.in_h, s.in_w = c.in_w, s.out_channels = c.out_c;
    s.kernel = c.k, s.stride = c.s, s.padding = c.p, s.output_padding = c.op;
    grconv::kernels::conv_transpose2d_f32_ref(s, xf.data(), wf.data(), bf.data(), yf.data());
  } else {
    grconv::kernels::Conv2dShape s;
    s.in_channels = c.in_c, s.in_h = c.in_h, s.in_w = c.in_w, s.out_channels = c.out_c;
    s.kernel_h = s.kernel_w = c.k, s.stride = c.s;
    s.pad_top = s.pad_left = s.pad_bottom = s.pad_right = c.p;
    grconv::kernels::conv2d_f32_ref(s, xf.data(), wf.data(), bf.data(), yf.data());
  }
  int worst = 0, exact = 0;
  for (int o = 0; o < c.out_c; ++o)
    for (int y = 0; y < l.g.out_h; ++y)
      for (int x = 0; x < l.g.out_w; ++x) {
        const double real = yf[(size_t(o) * l.g.out_h + y) * l.g.out_w + x];
        const int expect = std::clamp(int(std::lround(real / s_y)) + zy, 0, 255);
        const int got = out.at(y, x, o);
        worst = std::max(worst, std::abs(got - expect));
        exact += got == expect;
        ASSERT_LE(std::abs(got - expect), 1) << "o " << o << " y " << y << " x " << x << " real " << real;
      }
  // Nearly everything is exact; off-by-one only where the float value sits at a rounding boundary.
  EXPECT_GT(exact, int(0.97 * double(c.out_c) * l.g.out_h * l.g.out_w)) << "worst " << worst;
}

}  // namespace

TEST(Int8Ref, ConvWithinOneStepOfFloat) {
  const Case cases[] = {
      {false, 13, 11, 4, 5, 9, 1, 4, 0},  // conv1-like (9×9, 4 channels)
      {false, 12, 10, 6, 7, 4, 2, 1, 0},  // conv2/3-like (4×4 stride 2)
      {false, 9, 9, 12, 8, 3, 1, 1, 0},   // residual 3×3
      {false, 7, 8, 3, 2, 2, 1, 0, 0},    // heads-like 2×2, 3 channels (padded to 4)
      {false, 11, 11, 5, 3, 3, 2, 0, 0},  // odd size, stride 2, no padding
      {false, 10, 9, 17, 9, 5, 3, 2, 0},  // stride 3, odd channel counts
  };
  uint32_t seed = 1;
  for (const auto& c : cases) {
    SCOPED_TRACE(::testing::Message() << "k " << c.k << " s " << c.s << " p " << c.p << " c " << c.in_c);
    check_against_float(c, seed++);
  }
}

TEST(Int8Ref, TransposedWithinOneStepOfFloat) {
  const Case cases[] = {
      {true, 7, 7, 8, 5, 4, 2, 1, 1},  // conv4 (p 1, output_padding 1): 7 → 15
      {true, 8, 6, 6, 4, 4, 2, 2, 1},  // conv5 (p 2, output_padding 1)
      {true, 5, 6, 3, 3, 3, 2, 1, 0},  // k 3 s 2
      {true, 6, 6, 4, 4, 9, 1, 4, 0},  // conv6 as a transposed conv
      {true, 4, 5, 5, 2, 3, 3, 0, 2},  // stride 3, output padding 2
  };
  uint32_t seed = 100;
  for (const auto& c : cases) {
    SCOPED_TRACE(::testing::Message() << "k " << c.k << " s " << c.s << " p " << c.p << " op " << c.op);
    check_against_float(c, seed++);
  }
}

TEST(Int8Ref, ResultsDoNotDependOnRowSplitOrHaloContents) {
  std::mt19937 rng(7);
  for (bool transposed : {false, true}) {
    LayerData l;
    l.g = transposed ? transposed_geometry(9, 9, 8, 6, 4, 2, 1, 1) : conv_geometry(19, 17, 8, 6, 3, 1, 1);
    const int taps = l.g.kernel * l.g.kernel * l.g.in_c;
    std::uniform_int_distribution<int> wd(-127, 127);
    l.w.resize(size_t(l.g.out_c * taps));
    for (auto& v : l.w) v = int8_t(wd(rng));
    l.bias.assign(size_t(l.g.out_c), 50);
    l.set_multiplier(0.01);
    l.pack(9);
    const int halo = k8::input_halo(l.g, transposed);
    OwnedActivation in(l.g.in_h, l.g.in_w, l.g.in_c, halo, 9), a(l.g.out_h, l.g.out_w, 6, 0, 100),
        b(l.g.out_h, l.g.out_w, 6, 0, 100);
    in.fill_random(rng);
    auto run = transposed ? k8::conv_transpose_ref : k8::conv_ref;
    run(l.g, l.packed.get(), in.view, plain_stage(100), a.view, 0, l.g.out_h, nullptr);
    // Garbage in the halo: the reference never reads it (it treats outside taps as absent).
    for (int x = -halo; x < l.g.in_w + halo; ++x)
      for (int c = 0; c < in.view.pixel_stride; ++c) in.view.pixel(-1, x)[c] = 0xEE;
    const int cuts[] = {0, 1, 5, l.g.out_h / 2, l.g.out_h};
    for (size_t i = 0; i + 1 < std::size(cuts); ++i)
      run(l.g, l.packed.get(), in.view, plain_stage(100), b.view, cuts[i], cuts[i + 1], nullptr);
    EXPECT_EQ(a.interior(), b.interior()) << (transposed ? "transposed" : "conv");
  }
}

TEST(Int8Ref, GeometryHelpers) {
  // GR-ConvNet3 at 224: the halo each layer needs on its input.
  EXPECT_EQ(k8::input_halo(conv_geometry(224, 224, 4, 16, 9, 1, 4), false), 4);           // conv1
  EXPECT_EQ(k8::input_halo(conv_geometry(224, 224, 16, 32, 4, 2, 1), false), 1);          // conv2
  EXPECT_EQ(k8::input_halo(conv_geometry(56, 56, 64, 64, 3, 1, 1), false), 1);            // residual
  EXPECT_EQ(k8::input_halo(transposed_geometry(56, 56, 64, 32, 4, 2, 1, 1), true), 1);    // conv4 → 113
  EXPECT_EQ(k8::input_halo(transposed_geometry(113, 113, 32, 16, 4, 2, 2, 1), true), 1);  // conv5 → 225
  EXPECT_EQ(k8::input_halo(conv_geometry(225, 225, 16, 16, 9, 1, 4), false), 4);          // conv6 (unfused)
  EXPECT_EQ(k8::input_halo(conv_geometry(225, 225, 16, 4, 2, 1, 0), false), 0);           // heads (unfused)
  EXPECT_EQ(k8::input_halo(conv_geometry(225, 225, 16, 4, 10, 1, 4), false), 4);          // heads ∘ conv6
  // The library's geometry check accepts GR-ConvNet3's output sizes, written out here (not derived by this
  // file's helpers).
  const auto with_output = [](k8::ConvGeometry g, int out) {
    g.out_h = g.out_w = out;
    return g;
  };
  EXPECT_STREQ(k8::check_geometry(with_output(conv_geometry(225, 225, 16, 4, 10, 1, 4), 224), false), "");
  EXPECT_STREQ(k8::check_geometry(with_output(transposed_geometry(56, 56, 64, 32, 4, 2, 1, 1), 113), true), "");
  EXPECT_STREQ(k8::check_geometry(with_output(transposed_geometry(113, 113, 32, 16, 4, 2, 2, 1), 225), true), "");
  EXPECT_STRNE(k8::check_geometry(with_output(transposed_geometry(56, 56, 64, 32, 4, 2, 1, 1), 114), true), "");

  auto g = conv_geometry(224, 224, 4, 16, 9, 1, 4);
  EXPECT_STREQ(k8::check_geometry(g, false), "");
  g.out_h = 230;
  EXPECT_STRNE(k8::check_geometry(g, false), "");
  auto t = transposed_geometry(56, 56, 64, 32, 4, 2, 1, 1);
  EXPECT_STREQ(k8::check_geometry(t, true), "");
  t.out_h = 115;  // output_padding 3 ≥ stride
  EXPECT_STRNE(k8::check_geometry(t, true), "");
  t = transposed_geometry(56, 56, 64, 32, 4, 2, 1, 1);
  t.in_c = 0;
  EXPECT_STRNE(k8::check_geometry(t, true), "");
  t.in_c = 64, t.kernel = 40;
  EXPECT_STRNE(k8::check_geometry(t, true), "");
}
