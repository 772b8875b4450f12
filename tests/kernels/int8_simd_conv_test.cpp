// Every SIMD int8 convolution (plain, transposed, heads) of every built ISA against the scalar reference at
// tolerance 0: output bytes (float bits for the heads) equal, and nothing outside the interior channels written.
// Sweeps channel counts below/at/above the vector block, tile widths, strides, every padding, odd sizes
// (113, 225), the GR-ConvNet layer shapes, row splits, and page-fenced buffers for over-reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/int8_ops.hpp"
#include "simd_test_util.hpp"

namespace grconv::testing {
namespace {

using Fence = FencedBytes::Fence;

struct ConvCase {
  k8::ConvGeometry g;
  bool transposed = false;
  bool residual = false;
  int extra_in_halo = 0;  // the input halo may be larger than the minimum
  int out_halo = 1;
  bool relu = true;
  Fence fence = Fence::none;
  bool sensitive = false;           // small weights and inputs near the zero point, shift 0: no error hides in rounding
  bool int_min_multiplier = false;  // channel 0 gets multiplier INT32_MIN (the saturating high-multiply path)
  int right_shift = 0;  // > 0: every channel shifts right by this much, no left shifts, ReLU clamp at or above
                        // the zero point (the fused output stage on AVX-512 when ≤ kFusedMaxRight)
};

std::string describe(const ConvCase& c) {
  std::ostringstream s;
  const auto& g = c.g;
  s << (c.transposed ? "conv_transpose" : "conv") << " in " << g.in_h << "x" << g.in_w << "x" << g.in_c << " out "
    << g.out_h << "x" << g.out_w << "x" << g.out_c << " k" << g.kernel << " s" << g.stride << " pad " << g.pad_top
    << "," << g.pad_left << (c.residual ? " +residual" : "") << (c.relu ? " relu" : "") << " in_halo+"
    << c.extra_in_halo << " out_halo " << c.out_halo;
  return s.str();
}

// The accumulator of one output element straight from the definition (for failure messages).
int32_t definition_acc(const ConvCase& c, const RandomLayer& layer, const Activation& in, int oy, int ox, int o) {
  const auto& g = c.g;
  int64_t acc = layer.bias[size_t(o)];
  for (int ky = 0; ky < g.kernel; ++ky)
    for (int kx = 0; kx < g.kernel; ++kx) {
      int iy, ix;
      if (!c.transposed) {
        iy = oy * g.stride - g.pad_top + ky, ix = ox * g.stride - g.pad_left + kx;
      } else {
        const int ny = oy + g.pad_top - ky, nx = ox + g.pad_left - kx;
        if (ny < 0 || nx < 0 || ny % g.stride || nx % g.stride) continue;
        iy = ny / g.stride, ix = nx / g.stride;
      }
      if (iy < 0 || ix < 0 || iy >= g.in_h || ix >= g.in_w) continue;
      for (int i = 0; i < g.in_c; ++i)
        acc += (int32_t(in.at(iy, ix, i)) - in.view.zero_point) *
               int32_t(layer.weights[((size_t(o) * g.kernel + ky) * g.kernel + kx) * g.in_c + i]);
    }
  return int32_t(acc);
}

void run_conv_case(const k8::Int8Kernels& k, const ConvCase& c, uint32_t seed) {
  const auto& g = c.g;
  ASSERT_STREQ(k8::check_geometry(g, c.transposed), "") << describe(c);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> zp_dist(0, 255);
  const int32_t in_zp = zp_dist(rng), res_zp = zp_dist(rng);
  const int32_t out_zp = c.sensitive ? 128 : c.relu ? zp_dist(rng) % 64 : zp_dist(rng);
  const int halo = k8::input_halo(g, c.transposed) + c.extra_in_halo;
  Activation in(g.in_h, g.in_w, g.in_c, halo, in_zp, c.fence);
  if (c.sensitive) in.fill_random(rng, std::max(0, in_zp - 3), std::min(255, in_zp + 3));
  else in.fill_random(rng);
  Activation residual(g.out_h, g.out_w, g.out_c, 1, res_zp, c.fence == Fence::none ? Fence::none : Fence::before);
  residual.fill_random(rng);
  RandomLayer layer(g, in_zp, rng, !c.residual && c.right_shift == 0, c.sensitive);
  if (c.int_min_multiplier) layer.multiplier[0] = INT32_MIN;
  if (c.right_shift > 0)
    for (auto& s : layer.shift) s = -c.right_shift;
  if (c.residual)
    for (auto& s : layer.shift) s = std::min(s + k8::kResidualFineBits, k8::kMaxShift);  // in 2^-8 output steps

  k8::OutputStage stage;
  stage.zero_point = out_zp;
  stage.clamp_min = c.relu && !c.sensitive ? out_zp : std::uniform_int_distribution<int>(0, 20)(rng);
  if (c.right_shift > 0) stage.clamp_min = std::min(255, out_zp + int(seed % 3 == 0) * 2);
  stage.clamp_max = std::uniform_int_distribution<int>(235, 255)(rng);
  if (c.residual) {
    stage.residual = &residual.view;
    stage.residual_multiplier = std::uniform_int_distribution<int32_t>(int32_t(1) << 30, INT32_MAX)(rng);
    // Mostly the quantizer's case (a left shift of 6–9: the fast path); sometimes a right shift or an INT32_MIN
    // multiplier (the general path).
    stage.residual_shift = std::uniform_int_distribution<int>(-3, 9)(rng);
    if (seed % 5 == 0) stage.residual_multiplier = INT32_MIN;
  }

  // Reference.
  Activation expected(g.out_h, g.out_w, g.out_c, c.out_halo, out_zp);
  Aligned ref_packed(k8::ref_packed_size(g));
  k8::ref_pack(g, layer.params, ref_packed.get());
  if (c.transposed) k8::conv_transpose_ref(g, ref_packed.get(), in.view, stage, expected.view, 0, g.out_h, nullptr);
  else k8::conv_ref(g, ref_packed.get(), in.view, stage, expected.view, 0, g.out_h, nullptr);

  // SIMD, over a few row ranges (results must not depend on the split).
  Activation actual(g.out_h, g.out_w, g.out_c, c.out_halo, out_zp, c.fence == Fence::none ? Fence::none : Fence::after);
  const k8::ConvOp& op = c.transposed ? k.conv_transpose : k.conv;
  Aligned packed(op.packed_size(g));
  op.pack(g, layer.params, packed.get());
  Aligned scratch(op.scratch_size(g));
  std::vector<int> cuts = {0, g.out_h};
  if (g.out_h > 2) cuts.insert(cuts.begin() + 1, {g.out_h / 3, g.out_h / 3 + 1});
  for (size_t i = 0; i + 1 < cuts.size(); ++i)
    op.run(g, packed.get(), in.view, stage, actual.view, cuts[i], cuts[i + 1], scratch.get());

  const auto want = expected.all_bytes(), got = actual.all_bytes();
  ASSERT_EQ(want.size(), got.size());
  for (size_t i = 0; i < want.size(); ++i) {
    if (want[i] == got[i]) continue;
    int y, x, o;
    if (expected.interior_position(i, y, x, o)) {
      FAIL() << kernels::isa_name(k.isa) << " " << describe(c) << ": output (y " << y << ", x " << x << ", channel "
             << o << ") = " << int(got[i]) << ", reference " << int(want[i]) << "; accumulator "
             << definition_acc(c, layer, in, y, x, o) << ", multiplier " << layer.multiplier[size_t(o)] << ", shift "
             << layer.shift[size_t(o)] << ", zero points in " << in_zp << " out " << out_zp << " (seed " << seed << ")";
    }
    FAIL() << kernels::isa_name(k.isa) << " " << describe(c) << ": wrote byte " << i
           << " outside the interior channels (" << int(want[i]) << " → " << int(got[i]) << ")";
  }
}

class SimdConv : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { GRCONV_REQUIRE_SIMD_SET(GetParam(), set_); }
  k8::Int8Kernels set_{};
};

k8::ConvGeometry plain(int in_h, int in_w, int in_c, int out_c, int k, int s, int pad_top, int pad_left, int pad_bottom,
                       int pad_right) {
  k8::ConvGeometry g;
  g.in_h = in_h, g.in_w = in_w, g.in_c = in_c, g.out_c = out_c, g.kernel = k, g.stride = s;
  g.pad_top = pad_top, g.pad_left = pad_left;
  g.out_h = (in_h + pad_top + pad_bottom - k) / s + 1;
  g.out_w = (in_w + pad_left + pad_right - k) / s + 1;
  return g;
}

k8::ConvGeometry transposed(int in_h, int in_w, int in_c, int out_c, int k, int s, int pad, int out_pad_h,
                            int out_pad_w) {
  k8::ConvGeometry g;
  g.in_h = in_h, g.in_w = in_w, g.in_c = in_c, g.out_c = out_c, g.kernel = k, g.stride = s;
  g.pad_top = g.pad_left = pad;
  g.out_h = (in_h - 1) * s - 2 * pad + k + out_pad_h;
  g.out_w = (in_w - 1) * s - 2 * pad + k + out_pad_w;
  return g;
}

TEST_P(SimdConv, GrConvNetLayerShapesScaledDown) {
  uint32_t seed = 1;
  // conv1 (4 channels, 9×9 p4), conv2/conv3 (4×4 s2 p1), a residual pair (3×3 p1), conv6 as a plain 9×9
  // conv, for C = 16 and C = 32, on small images.
  for (int c : {16, 32}) {
    run_conv_case(set_, {plain(19, 23, 4, c, 9, 1, 4, 4, 4, 4)}, seed++);
    run_conv_case(set_, {plain(18, 26, c, 2 * c, 4, 2, 1, 1, 1, 1)}, seed++);
    run_conv_case(set_, {plain(10, 14, 2 * c, 4 * c, 4, 2, 1, 1, 1, 1)}, seed++);
    run_conv_case(set_, {plain(9, 13, 4 * c, 4 * c, 3, 1, 1, 1, 1, 1)}, seed++);
    ConvCase res{plain(9, 13, 4 * c, 4 * c, 3, 1, 1, 1, 1, 1)};
    res.residual = true, res.relu = false;
    run_conv_case(set_, res, seed++);
    ConvCase conv6{plain(11, 17, c, c, 9, 1, 4, 4, 4, 4)};
    conv6.relu = false;
    run_conv_case(set_, conv6, seed++);
    run_conv_case(set_, {transposed(7, 9, 4 * c, 2 * c, 4, 2, 1, 1, 1), true}, seed++);  // conv4
    run_conv_case(set_, {transposed(9, 8, 2 * c, c, 4, 2, 2, 1, 1), true}, seed++);      // conv5
  }
}

TEST_P(SimdConv, ChannelCountsAroundTheBlock) {
  uint32_t seed = 100;
  for (int in_c : {1, 3, 4, 5, 8, 12, 16, 17, 20, 32, 33})
    for (int out_c : {1, 3, 4, 5, 8, 9, 15, 16, 17, 24, 31, 32, 33, 40, 48, 64, 65}) {
      ConvCase c{plain(4, 7, in_c, out_c, 3, 1, 1, 1, 1, 1)};
      c.relu = (in_c + out_c) % 2 == 0;
      c.int_min_multiplier = out_c % 4 == 1;
      run_conv_case(set_, c, seed++);
      if (HasFatalFailure()) return;
    }
}

TEST_P(SimdConv, TileWidthsStridesAndEveryPadding) {
  uint32_t seed = 1000;
  for (int k : {1, 2, 3, 4, 5})
    for (int s : {1, 2, 3})
      for (int pt = 0; pt < k; ++pt)
        for (int pb = 0; pb < k; ++pb) {
          const int pl = (pt + 1) % k, pr = pb;
          for (int w : {1, 2, 5, 11, 12, 13, 16, 17, 25, 31}) {
            const k8::ConvGeometry g = plain(3 + (w % 3), w, 8, 20, k, s, pt, pl, pb, pr);
            if (g.out_h < 1 || g.out_w < 1) continue;
            if (k8::check_geometry(g, false)[0] != '\0') continue;  // stride leaves padding unused
            ConvCase c{g};
            c.extra_in_halo = w % 2;
            c.out_halo = w % 3;
            run_conv_case(set_, c, seed++);
            if (HasFatalFailure()) return;
          }
        }
}

// One channel block at stride 1 with 2- or 9-tap rows (the kernel-width blocked tiles on AVX-512, with a fixed
// pixel step for 4- and 32-byte pixels): every tile width, channel tails, sub-pixel phases.
TEST_P(SimdConv, KernelWidthBlockedTiles) {
  uint32_t seed = 3000;
  for (int out_c : {3, 16})
    for (int w = 1; w <= 47; w += (w < 26 ? 1 : 7)) {
      // 4-byte pixels (1–4 channels: the fixed-step tiles of C = 16 conv1) and 16-byte pixels.
      ConvCase nine{plain(2 + w % 2, w, w % 2 ? 16 : 1 + w % 4, out_c, 9, 1, 4, 4 - w % 3, 4, 8 - w % 5)};
      nine.sensitive = w % 3 == 0;
      if (nine.g.out_w >= 1 && k8::check_geometry(nine.g, false)[0] == '\0') run_conv_case(set_, nine, seed++);
      ConvCase two{plain(3, w, 16, out_c, 2, 1, w % 2, 0, 0, w % 2)};
      two.sensitive = w % 3 == 1;
      run_conv_case(set_, two, seed++);
      // 32-byte pixels (29–32 channels): the fixed-step tiles of C = 16 conv5, here as a plain convolution.
      ConvCase two32{plain(2 + w % 2, w, 29 + w % 4, out_c, 2, 1, 1 - w % 2, w % 2, w % 2, 0)};
      two32.sensitive = w % 3 == 0;
      run_conv_case(set_, two32, seed++);
      ConvCase sub{transposed(2, w, 32, out_c, 4, 2, 1 + w % 2, 1, w % 2), true};
      sub.sensitive = w % 3 == 2;
      run_conv_case(set_, sub, seed++);
      if (HasFatalFailure()) return;
    }
}

TEST_P(SimdConv, OddAndLargeSizes) {
  uint32_t seed = 5000;
  run_conv_case(set_, {plain(5, 113, 4, 16, 9, 1, 4, 4, 4, 4)}, seed++);
  run_conv_case(set_, {plain(4, 225, 16, 16, 3, 1, 1, 1, 1, 1)}, seed++);
  run_conv_case(set_, {plain(6, 225, 16, 32, 4, 2, 1, 1, 1, 1)}, seed++);
  run_conv_case(set_, {transposed(3, 113, 32, 16, 4, 2, 2, 1, 1), true}, seed++);
  run_conv_case(set_, {plain(1, 1, 4, 16, 1, 1, 0, 0, 0, 0)}, seed++);
  run_conv_case(set_, {plain(1, 1, 4, 16, 3, 1, 1, 1, 1, 1)}, seed++);
  run_conv_case(set_, {plain(28, 28, 64, 64, 3, 1, 1, 1, 1, 1)}, seed++);
  ConvCase res{plain(20, 20, 128, 128, 3, 1, 1, 1, 1, 1)};
  res.residual = true, res.relu = false;
  run_conv_case(set_, res, seed++);
}

TEST_P(SimdConv, TransposedEveryStridePaddingAndOutputPadding) {
  uint32_t seed = 8000;
  for (int k : {1, 2, 3, 4, 5, 9})
    for (int s : {1, 2, 3})
      for (int p = 0; p < k; ++p)
        for (int op = 0; op < s; ++op)
          for (int w : {1, 2, 6, 13}) {
            const k8::ConvGeometry g = transposed(2 + w % 3, w, 12, 17, k, s, p, (op + 1) % s, op);
            if (g.out_h < 1 || g.out_w < 1) continue;
            ConvCase c{g, true};
            c.extra_in_halo = op % 2;
            run_conv_case(set_, c, seed++);
            if (HasFatalFailure()) return;
          }
}

// Every tap matters: a wrong weight, a missed tap or a shifted window changes the output byte.
TEST_P(SimdConv, SmallAccumulatorsSeeEveryTap) {
  uint32_t seed = 20000;
  std::vector<ConvCase> cases = {
      {plain(7, 19, 4, 32, 9, 1, 4, 4, 4, 4)},         {plain(8, 14, 16, 32, 4, 2, 1, 1, 1, 1)},
      {plain(6, 15, 32, 64, 3, 1, 1, 1, 1, 1)},        {plain(5, 17, 16, 16, 9, 1, 4, 4, 4, 4)},
      {plain(6, 13, 5, 17, 3, 2, 2, 1, 0, 2)},         {transposed(6, 7, 32, 16, 4, 2, 1, 1, 1), true},
      {transposed(7, 5, 16, 16, 4, 2, 2, 1, 1), true}, {transposed(5, 6, 8, 9, 5, 3, 2, 2, 1), true},
  };
  for (auto& c : cases) {
    c.sensitive = true;
    run_conv_case(set_, c, seed++);
    if (HasFatalFailure()) return;
  }
  ConvCase r{plain(6, 15, 64, 64, 3, 1, 1, 1, 1, 1)};
  r.sensitive = true, r.residual = true;
  run_conv_case(set_, r, seed++);
}

// ReLU layers whose channels all shift right (the quantizer's usual case): on AVX-512 the fused one-rounding
// output stage. Every tile kind (two blocks, one block, kernel-width, sub-pixel), channel tails, clamp_min at and
// above the zero point, small weights with shift 1 (exact halves everywhere), the largest fused shift (22) and
// one more (23: the two-step stage).
TEST_P(SimdConv, ReluRightShiftsOnly) {
  uint32_t seed = 40000;
  std::vector<ConvCase> shapes = {
      {plain(5, 23, 4, 32, 9, 1, 4, 4, 4, 4)},         {plain(4, 21, 4, 16, 9, 1, 4, 4, 4, 4)},
      {plain(6, 26, 16, 32, 4, 2, 1, 1, 1, 1)},        {plain(5, 14, 64, 64, 3, 1, 1, 1, 1, 1)},
      {plain(4, 13, 20, 17, 3, 1, 1, 1, 1, 1)},        {plain(3, 31, 8, 5, 3, 2, 1, 0, 1, 2)},
      {transposed(5, 9, 64, 32, 4, 2, 1, 1, 1), true}, {transposed(6, 11, 32, 16, 4, 2, 2, 1, 1), true},
      {transposed(4, 7, 12, 9, 3, 2, 1, 1, 0), true},
  };
  for (const ConvCase& shape : shapes)
    for (int variant = 0; variant < 5; ++variant) {
      ConvCase c = shape;
      c.relu = true;
      const int typical = 12 + int(seed % 8);
      c.right_shift = variant == 0 ? typical : variant == 1 ? 1 : variant == 2 ? 22 : variant == 3 ? 23 : typical;
      c.sensitive = variant == 1;  // weights in [−2, 2]: outputs near the zero point, exact halves at shift 1
      run_conv_case(set_, c, seed++);
      if (HasFatalFailure()) return;
    }
}

TEST_P(SimdConv, ResidualWithChannelTails) {
  uint32_t seed = 9000;
  for (int c : {4, 5, 16, 17, 33, 64}) {
    ConvCase r{plain(5, 14, c, c, 3, 1, 1, 1, 1, 1)};
    r.residual = true;
    r.relu = c % 2 == 1;
    run_conv_case(set_, r, seed++);
    if (HasFatalFailure()) return;
  }
}

// Buffers that end (or begin) exactly at their declared guard bytes, next to an inaccessible page.
TEST_P(SimdConv, StaysInsideTheDeclaredGuardBytes) {
  uint32_t seed = 9500;
  for (int c : {4, 5, 16, 17, 32}) {
    ConvCase a{plain(6, 13, c, c + 3, 3, 1, 1, 1, 1, 1)};
    a.fence = Fence::after;
    a.out_halo = 0;
    run_conv_case(set_, a, seed++);
    ConvCase b = a;
    b.fence = Fence::before;
    b.residual = true;
    run_conv_case(set_, b, seed++);
    ConvCase t{transposed(5, 7, c, c, 4, 2, 1, 1, 1), true};
    t.fence = Fence::after;
    t.out_halo = 0;
    run_conv_case(set_, t, seed++);
    ConvCase nine{plain(5, 9, c, 16, 9, 1, 4, 4, 4, 4)};
    nine.fence = Fence::before;
    nine.out_halo = 0;
    run_conv_case(set_, nine, seed++);
  }
}

// The neon_i8mm usmmla path takes every plain and transposed convolution with ≥ 8 input channels (on the
// other ISAs these are more engine cases): 8-byte steps that straddle two pixels (channel_stride % 8 == 4:
// in_c 9, 17), output channel pairs and 8-channel block tails of 1–9 channels, odd pixel counts (the
// duplicated matrix row), the network's 3×3, 4×4 s2 and sub-pixel transposed shapes, residual and ReLU on/off,
// row splits, fenced buffers.
TEST_P(SimdConv, MatrixMultiplyChannelPairsAndBlockTails) {
  uint32_t seed = 30000;
  for (int in_c : {8, 9, 16, 17, 32, 64, 128})
    for (int out_c : {1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17, 32, 64}) {
      const int v = in_c + out_c;  // varies width, padding, epilogue and fence from case to case
      ConvCase a{plain(3 + v % 2, 5 + 2 * (v % 4), in_c, out_c, 3, 1, 1, 1, 1, 1)};
      a.residual = v % 3 == 0;
      a.relu = v % 2 == 0;
      a.int_min_multiplier = v % 7 == 0;
      if (v % 5 == 0) a.fence = Fence::after, a.out_halo = 0;
      run_conv_case(set_, a, seed++);
      ConvCase b{plain(6 + v % 3, 9 + v % 5, in_c, out_c, 4, 2, 1, 1, 1 - v % 2, 1)};
      b.residual = v % 4 == 1;
      b.relu = v % 2 == 1;
      if (v % 5 == 1) b.fence = Fence::before;
      run_conv_case(set_, b, seed++);
      ConvCase t{transposed(3 + v % 2, 4 + v % 3, in_c, out_c, 4, 2, 1 + v % 2, 1, v % 2), true};
      t.residual = v % 3 == 1;
      t.relu = v % 2 == 0;
      if (v % 5 == 2) t.fence = Fence::after, t.out_halo = 0;
      run_conv_case(set_, t, seed++);
      if (HasFatalFailure()) return;
    }
}

// Every tile width 1…17 (8-pixel tiles, spread remainders), every kernel size, stride and padding, with an
// 8-byte step that straddles pixels (in_c 12) and a block tail (13 outputs = 8 + 5).
TEST_P(SimdConv, MatrixMultiplyEveryTileWidthStrideAndPadding) {
  uint32_t seed = 32000;
  for (int k : {1, 2, 3, 4, 5})
    for (int s : {1, 2, 3})
      for (int pt = 0; pt < k; ++pt) {
        const int pl = (pt + 1) % k, pb = (k - 1 - pt), pr = pt;
        for (int w : {1, 2, 3, 7, 8, 9, 15, 16, 17}) {
          const k8::ConvGeometry g = plain(2 + w % 3, w, w % 2 ? 12 : 8, 13, k, s, pt, pl, pb, pr);
          if (g.out_h < 1 || g.out_w < 1 || k8::check_geometry(g, false)[0] != '\0') continue;
          ConvCase c{g};
          c.residual = w % 3 == 0;
          c.relu = w % 2 == 0;
          c.extra_in_halo = (w + k) % 2;
          c.out_halo = w % 3;
          if (w == 17) c.fence = Fence::after, c.out_halo = 0;
          run_conv_case(set_, c, seed++);
          if (HasFatalFailure()) return;
        }
      }
}

// Weights in [−2, 2] and inputs near the zero point: a wrong byte position inside an 8-byte step, a swapped
// channel pair or pixel row changes the output.
TEST_P(SimdConv, MatrixMultiplySmallAccumulatorsSeeEveryByte) {
  uint32_t seed = 34000;
  std::vector<ConvCase> cases = {
      {plain(5, 11, 9, 7, 3, 1, 1, 1, 1, 1)},         {plain(6, 13, 17, 12, 4, 2, 1, 1, 1, 1)},
      {plain(4, 9, 8, 16, 1, 1, 0, 0, 0, 0)},         {plain(5, 7, 20, 9, 5, 2, 2, 2, 2, 2)},
      {transposed(4, 5, 9, 11, 4, 2, 1, 1, 1), true}, {transposed(3, 7, 17, 8, 3, 2, 1, 0, 1), true},
      {plain(3, 15, 64, 64, 3, 1, 1, 1, 1, 1)},
  };
  for (auto& c : cases) {
    c.sensitive = true;
    run_conv_case(set_, c, seed++);
    if (HasFatalFailure()) return;
  }
}

// ---- Heads: float output, compared bit for bit ---------------------------------------------------------------

struct HeadsCase {
  k8::ConvGeometry g;
  Fence fence;
  int extra_in_halo;      // the input halo may be larger than the minimum
  std::vector<int> cuts;  // row ranges [cuts[i], cuts[i + 1]) run in turn (empty: two halves)
  HeadsCase(const k8::ConvGeometry& geometry, Fence f = Fence::none, int extra_halo = 0, std::vector<int> row_cuts = {})
      : g(geometry), fence(f), extra_in_halo(extra_halo), cuts(std::move(row_cuts)) {}
};

std::string describe(const HeadsCase& c) {
  std::ostringstream s;
  const auto& g = c.g;
  s << "heads in " << g.in_h << "x" << g.in_w << "x" << g.in_c << " out " << g.out_h << "x" << g.out_w << "x" << g.out_c
    << " k" << g.kernel << " s" << g.stride << " pad " << g.pad_top << "," << g.pad_left << " halo+" << c.extra_in_halo;
  return s.str();
}

// The heads through the set's own pack / scratch / run (an ISA may pack the heads differently from its plain
// convolution).
void run_heads_case(const k8::Int8Kernels& k, const HeadsCase& c, uint32_t seed) {
  const auto& g = c.g;
  ASSERT_STREQ(k8::check_geometry(g, false), "") << describe(c);
  const k8::HeadsOp& op = k.heads;
  std::mt19937 rng(seed);
  const int32_t zp = std::uniform_int_distribution<int>(0, 255)(rng);
  Activation in(g.in_h, g.in_w, g.in_c, k8::input_halo(g, false) + c.extra_in_halo, zp, c.fence);
  in.fill_random(rng);
  RandomLayer layer(g, zp, rng, false);
  const int heads = g.out_c;
  std::vector<std::vector<float>> want(static_cast<size_t>(heads)), got(static_cast<size_t>(heads));
  const int64_t row_stride = g.out_w + 3;  // the 3 floats past each row must stay untouched
  k8::FloatPlanes pw, pg;
  pw.row_stride = pg.row_stride = row_stride;
  for (int o = 0; o < heads; ++o) {
    want[size_t(o)].assign(size_t(row_stride * g.out_h), -7.0f);
    got[size_t(o)].assign(size_t(row_stride * g.out_h), -7.0f);
    pw.planes[o] = want[size_t(o)].data();
    pg.planes[o] = got[size_t(o)].data();
  }
  Aligned ref_packed(k8::ref_packed_size(g));
  k8::ref_pack(g, layer.params, ref_packed.get());
  k8::heads_ref(g, ref_packed.get(), in.view, pw, 0, g.out_h, nullptr);
  Aligned packed(op.packed_size(g));
  op.pack(g, layer.params, packed.get());
  Aligned scratch(op.scratch_size(g));
  std::vector<int> cuts = c.cuts.empty() ? std::vector<int>{0, g.out_h / 2, g.out_h} : c.cuts;
  for (size_t i = 0; i + 1 < cuts.size(); ++i)
    op.run(g, packed.get(), in.view, pg, cuts[i], cuts[i + 1], scratch.get());
  for (int o = 0; o < heads; ++o)
    for (size_t i = 0; i < want[size_t(o)].size(); ++i) {
      uint32_t a, b;
      std::memcpy(&a, &want[size_t(o)][i], 4);
      std::memcpy(&b, &got[size_t(o)][i], 4);
      ASSERT_EQ(a, b) << kernels::isa_name(k.isa) << " " << describe(c) << ": plane " << o << " (y "
                      << i / size_t(row_stride) << ", x " << i % size_t(row_stride) << ") = " << got[size_t(o)][i]
                      << ", reference " << want[size_t(o)][i] << " (seed " << seed << ")";
    }
}

TEST_P(SimdConv, HeadsBitExactFloat) {
  uint32_t seed = 12000;
  for (int in_c : {4, 5, 16, 17, 32})
    for (int heads : {1, 2, 4, 5, 8})
      for (int w : {2, 3, 17, 30}) {
        run_heads_case(set_, {plain(3 + w % 4, w, in_c, heads, 2, 1, 0, 0, 0, 0)}, seed++);
        if (HasFatalFailure()) return;
      }
  for (int in_c : {4, 5, 16, 17, 32}) {
    run_heads_case(set_, {plain(5, 225, in_c, 4, 2, 1, 0, 0, 0, 0), Fence::after}, seed++);
    run_heads_case(set_, {plain(5, 226, in_c, 3, 2, 1, 0, 0, 0, 0), Fence::before}, seed++);
    run_heads_case(set_, {plain(4, 31, in_c, 4, 2, 1, 0, 0, 0, 0), Fence::after}, seed++);
  }
}

// The executor's heads: conv6 ∘ heads composed into one 10×10 convolution, padding 4 (224 from 225), at every
// channel count around the 4-channel groups and every row tail around the 8- and 16-pixel vectors.
TEST_P(SimdConv, HeadsComposedTenByTenEveryWidthAndChannelCount) {
  uint32_t seed = 13000;
  for (int in_c : {1, 3, 4, 5, 16, 17, 32})
    for (int out_w : {1, 7, 15, 16, 17, 31, 113, 225}) {
      HeadsCase c{plain(2 + out_w % 3, out_w + 1, in_c, 4, 10, 1, 4, 4, 4, 4)};
      c.fence = out_w % 2 ? Fence::after : Fence::before;
      run_heads_case(set_, c, seed++);
      if (HasFatalFailure()) return;
    }
}

// Every kernel size and padding the geometry allows, uneven padding, a larger halo than needed, fewer heads.
TEST_P(SimdConv, HeadsEveryKernelAndPadding) {
  uint32_t seed = 14000;
  for (int k : {1, 2, 3, 5, 9, 10})
    for (int pt = 0; pt < std::min(k, 5); ++pt)
      for (int w : {1, 17, 40}) {
        const int pl = (pt + 1) % std::min(k, 5), pb = (pt + w) % k, pr = (k - 1 - pt + w) % k;
        constexpr int kChannels[] = {3, 16, 29, 32};
        const int in_c = kChannels[(pt + w + k) % 4];
        const k8::ConvGeometry g = plain(2 + k, w, in_c, 4 - pt % 2, k, 1, pt, pl, pb, pr);
        if (g.out_h < 1 || g.out_w < 1 || k8::check_geometry(g, false)[0] != '\0') continue;
        HeadsCase c{g};
        c.extra_in_halo = w % 2;
        run_heads_case(set_, c, seed++);
        if (HasFatalFailure()) return;
      }
}

// Channel strides that are multiples of 16 with padded channels (13 → 16, 29 → 32, 45 → 48) and even kernels:
// the aarch64 heads take their taps in pairs there (conv_tile_tap_pairs), every row tail around its 10 pixels.
TEST_P(SimdConv, HeadsEvenKernelsOnSixteenByteChannelStrides) {
  uint32_t seed = 14500;
  for (int in_c : {13, 16, 29, 45})
    for (int k : {2, 4, 6, 10})
      for (int w : {1, 9, 10, 11, 21, 41}) {
        const int pad = (k - 1) / 2;
        const k8::ConvGeometry g = plain(1 + k + w % 3, w + k - 1 - 2 * pad, in_c, 1 + w % 4, k, 1, pad, pad, pad, pad);
        if (g.out_h < 1 || g.out_w < 1 || k8::check_geometry(g, false)[0] != '\0') continue;
        HeadsCase c{g};
        c.fence = w % 2 ? Fence::after : Fence::before;
        run_heads_case(set_, c, seed++);
        if (HasFatalFailure()) return;
      }
}

// Results never depend on how the rows are split across calls (threads), tiny images included.
TEST_P(SimdConv, HeadsRowSplitsAndTinyImages) {
  uint32_t seed = 15000;
  for (int in_c : {16, 32}) {
    run_heads_case(set_, {plain(23, 37, in_c, 4, 10, 1, 4, 4, 4, 4), Fence::none, 0, {0, 1, 4, 11, 12, 21, 22}},
                   seed++);
    run_heads_case(set_, {plain(13, 50, in_c, 4, 10, 1, 4, 4, 4, 4), Fence::after, 0, {0, 3, 4, 5, 12}}, seed++);
  }
  run_heads_case(set_, {plain(1, 1, 16, 4, 10, 1, 4, 4, 5, 5), Fence::before}, seed++);
  run_heads_case(set_, {plain(1, 1, 32, 4, 10, 1, 4, 4, 5, 5), Fence::after}, seed++);
  run_heads_case(set_, {plain(2, 3, 5, 4, 10, 1, 4, 4, 4, 4), Fence::after}, seed++);
  run_heads_case(set_, {plain(1, 1, 1, 4, 1, 1, 0, 0, 0, 0), Fence::after}, seed++);
  // Outside the pixel-lane kernels' scope (stride 2): the generic path, still bit-exact.
  run_heads_case(set_, {plain(9, 21, 16, 4, 4, 2, 1, 1, 1, 1)}, seed++);
}

// ---- Input quantization ----------------------------------------------------------------------------------

TEST_P(SimdConv, QuantizeInputMatchesTheReference) {
  std::mt19937 rng(777);
  for (int c : {1, 2, 3, 4, 5})
    for (int w : {1, 15, 16, 17, 33, 225}) {
      const int h = 3;
      std::vector<float> input(static_cast<size_t>(c * h * w)), inv_scale(static_cast<size_t>(c));
      std::normal_distribution<float> n(0.0f, 1.5f);
      for (auto& v : input) v = n(rng);
      for (int ch = 0; ch < c; ++ch) inv_scale[size_t(ch)] = std::ldexp(1.0f, 3 + ch);  // exact products
      // Edge values: exact ties, huge, infinite, signed zero, the clamp itself.
      const float edges[] = {0.0625f,  0.1875f,   -0.0625f, -0.3125f, 1e9f,    -1e9f,
                             INFINITY, -INFINITY, -0.0f,    8192.0f,  3.0e38f, 8191.9375f};
      for (size_t i = 0; i < std::size(edges) && i < input.size(); ++i) input[i * 7 % input.size()] = edges[i];
      const int32_t zp = int32_t(rng() % 256);
      Activation want(h, w, c, 1, zp), got(h, w, c, 1, zp);
      k8::quantize_input_ref(input.data(), inv_scale.data(), want.view, 0, h);
      set_.quantize_input(input.data(), inv_scale.data(), got.view, 0, 1);
      set_.quantize_input(input.data(), inv_scale.data(), got.view, 1, h);
      const auto a = want.all_bytes(), b = got.all_bytes();
      for (size_t i = 0; i < a.size(); ++i) {
        int y, x, ch;
        if (a[i] == b[i]) continue;
        if (want.interior_position(i, y, x, ch))
          FAIL() << GetParam() << " quantize_input c " << c << " w " << w << ": (y " << y << ", x " << x << ", c " << ch
                 << ") input " << input[size_t(ch) * h * w + size_t(y) * w + x] << " → " << int(b[i]) << ", reference "
                 << int(a[i]);
        FAIL() << GetParam() << " quantize_input c " << c << " w " << w << ": wrote byte " << i
               << " outside the interior";
      }
    }
}

// ---- The dispatch table serves these kernels ------------------------------------------------------------------

// int8_kernels() hands out the very set the sweeps above tested, complete, every op named after its ISA.
TEST_P(SimdConv, DispatchTableServesThisSetComplete) {
  const k8::Int8Kernels& table = k8::int8_kernels(set_.isa);
  EXPECT_EQ(table.isa, set_.isa);
  EXPECT_EQ(table.conv.run, set_.conv.run);
  EXPECT_EQ(table.heads.pack, set_.heads.pack);
  const std::string suffix = std::string("__") + kernels::isa_name(set_.isa);
  for (const k8::ConvOp* op : {&table.conv, &table.conv_transpose}) {
    ASSERT_NE(op->name, nullptr);
    EXPECT_TRUE(std::string(op->name).ends_with(suffix)) << op->name;
    EXPECT_TRUE(op->packed_size && op->pack && op->scratch_size && op->run) << op->name;
  }
  ASSERT_NE(table.heads.name, nullptr);
  EXPECT_TRUE(std::string(table.heads.name).ends_with(suffix)) << table.heads.name;
  EXPECT_TRUE(table.heads.packed_size && table.heads.pack && table.heads.scratch_size && table.heads.run);
  ASSERT_NE(table.quantize_input_name, nullptr);
  EXPECT_TRUE(std::string(table.quantize_input_name).ends_with(suffix)) << table.quantize_input_name;
  EXPECT_NE(table.quantize_input, nullptr);
  EXPECT_TRUE(table.fixed_point.srdhm && table.fixed_point.rounding_divide_by_pot &&
              table.fixed_point.multiply_by_quantized_multiplier);
  // A name is the symbol and its tile: no two ops of the table share one.
  EXPECT_STRNE(table.conv.name, table.conv_transpose.name);
  EXPECT_STRNE(table.conv.name, table.heads.name);
}

INSTANTIATE_TEST_SUITE_P(Isa, SimdConv, ::testing::ValuesIn(built_simd_isa_names()),
                         [](const auto& p) { return p.param; });

}  // namespace
}  // namespace grconv::testing
