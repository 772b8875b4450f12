// Calibration, quantizer, int8 model file and executor on small random GR-ConvNet3s (no ../shared needed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "common/shared_data.hpp"
#include "int8_test_util.hpp"
#include "kernels/int8/dispatch.hpp"
#include "model/base/error.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/graph/float_model.hpp"
#include "model/runtime/quant/arena.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/runtime/quant/int8_executor.hpp"
#include "model/runtime/quant/int8_model_file.hpp"
#include "model/tools/quant/quantizer.hpp"
#include "model/runtime/network.hpp"

using namespace grconv;
namespace tu = grconv::testing;
using namespace grconv::quant;
namespace k8 = grconv::kernels::int8;

namespace {

constexpr int kSize = 32;

// Calibrated on three random frames (plus `also`, when given: executor-fidelity tests calibrate on the frame they
// evaluate so that clipping does not mask arithmetic errors; calibration quality is tested on real data).
QuantizedModel small_model(const Architecture& arch, CalibrationMethod method = CalibrationMethod::mse,
                           const Tensor* also = nullptr) {
  const ModelWeights w = tu::random_weights(arch, 42);
  Calibrator cal(w);
  for (uint32_t s = 0; s < 3; ++s) cal.add_frame(tu::random_input(arch.input_channels, kSize, kSize, 100 + s));
  if (also) cal.add_frame(*also);
  CalibrationOptions opt;
  opt.method = method;
  return quantize_model(w, cal.ranges(opt), {{"method", to_string(method)}, {"source", "random"}});
}

double max_abs_diff(const Tensor& a, const Tensor& b) {
  double m = 0;
  for (size_t i = 0; i < a.data.size(); ++i) m = std::max(m, double(std::fabs(a.data[i] - b.data[i])));
  return m;
}

double max_abs(const Tensor& a) {
  double m = 0;
  for (float v : a.data) m = std::max(m, double(std::fabs(v)));
  return m;
}

}  // namespace

TEST(Arena, PlansNonOverlappingLiveBuffersAndReusesDeadOnes) {
  const std::vector<ArenaRequest> chain = {{1000, 0, 1}, {2000, 1, 2}, {1000, 2, 3}, {500, 3, 4}, {3000, 0, 4}};
  const ArenaPlan plan = plan_arena(chain);
  EXPECT_TRUE(arena_plan_is_valid(chain, plan));
  for (size_t off : plan.offsets) EXPECT_EQ(off % 64, 0u);
  // Peak live set is {3000, 2000, 1000} (steps 1–2): the plan reaches it, far below the plain sum.
  EXPECT_LE(plan.total_bytes, size_t(3008 + 2048 + 1024));
  EXPECT_LT(plan.total_bytes, size_t(7500));
  ArenaPlan bad = plan;
  bad.offsets[1] = bad.offsets[0];
  EXPECT_FALSE(arena_plan_is_valid(chain, bad));
}

TEST(Calibration, HistogramGrowsExactlyAndAnswersQuantiles) {
  Histogram h;
  std::vector<float> a(1000);
  for (int i = 0; i < 1000; ++i) a[size_t(i)] = float(i) / 1000.0f;  // [0, 1)
  h.add(a.data(), a.size());
  const double r0 = h.range();
  std::vector<float> b = {7.5f, -3.0f};
  h.add(b.data(), b.size());  // the range doubles several times, merging bins
  EXPECT_GT(h.range(), r0);
  EXPECT_GE(h.range(), 7.5);
  EXPECT_EQ(h.count(), 1002u);
  uint64_t total = 0;
  for (auto c : h.bins()) total += c;
  EXPECT_EQ(total, 1002u);
  EXPECT_EQ(h.min(), -3.0);
  EXPECT_EQ(h.max(), 7.5);
  EXPECT_NEAR(h.quantile(0.5), 0.5, 0.01);
  EXPECT_EQ(h.quantile(1.0), 7.5);
  // The percentile method ignores the two outliers, minmax keeps them, mse clips somewhere in between.
  CalibrationOptions pct{CalibrationMethod::percentile, 99.0};
  const TensorRange rp = choose_range(h, pct, false);
  EXPECT_NEAR(rp.hi, 0.99, 0.02);
  EXPECT_NEAR(rp.lo, 0.0, 0.02);
  const TensorRange rm = choose_range(h, {CalibrationMethod::minmax, 0}, false);
  EXPECT_EQ(rm.hi, 7.5);
  EXPECT_EQ(rm.lo, -3.0);
  const TensorRange re = choose_range(h, {CalibrationMethod::mse, 0}, false);
  EXPECT_LT(re.hi, 7.5);
  EXPECT_LE(h.quantization_mse(re.lo, re.hi), h.quantization_mse(rm.lo, rm.hi));
  EXPECT_THROW(choose_range(h, {CalibrationMethod::percentile, 30.0}, false), Error);
  EXPECT_THROW(parse_calibration_method("kl"), Error);
}

TEST(Quantizer, ProducesAConsistentModel) {
  const QuantizedModel m = small_model({8, 4, 4});
  EXPECT_EQ(m.layers.size(), size_t(3 + 2 * kResidualBlocks + 2 + 1));  // conv6 fused into the heads
  EXPECT_EQ(m.layers.back().kernel, 10);
  EXPECT_EQ(m.tensors.at("conv1").zero_point, 0);  // after a ReLU
  EXPECT_EQ(m.tensors.at("input").scale.size(), 4u);
  EXPECT_NE(m.tensors.at("res3").zero_point, 0);  // signed (no ReLU after the residual add)
  for (const auto& l : m.layers)
    for (int8_t v : l.weights) ASSERT_GE(v, -127);
  EXPECT_NO_THROW(validate_quantized_model(m));
}

TEST(Int8ModelFile, RoundTripsExactly) {
  tu::TempDir dir;
  const QuantizedModel m = small_model({8, 4, 4});
  save_int8_model(dir / "m.grcv", m);
  const QuantizedModel r = load_int8_model(dir / "m.grcv");
  EXPECT_EQ(r.arch, m.arch);
  // Every field of every layer, bit for bit (floats compared exactly: the file stores them as they are).
  ASSERT_EQ(r.layers.size(), m.layers.size());
  for (size_t i = 0; i < m.layers.size(); ++i) {
    const QuantizedLayer &a = r.layers[i], &b = m.layers[i];
    SCOPED_TRACE(b.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.in_channels, b.in_channels);
    EXPECT_EQ(a.out_channels, b.out_channels);
    EXPECT_EQ(a.kernel, b.kernel);
    EXPECT_EQ(a.stride, b.stride);
    EXPECT_EQ(a.padding, b.padding);
    EXPECT_EQ(a.output_padding, b.output_padding);
    EXPECT_EQ(a.relu, b.relu);
    EXPECT_EQ(a.input, b.input);
    EXPECT_EQ(a.output, b.output);
    EXPECT_EQ(a.residual, b.residual);
    EXPECT_EQ(a.weights, b.weights);
    EXPECT_EQ(a.bias, b.bias);
    EXPECT_EQ(a.multiplier, b.multiplier);
    EXPECT_EQ(a.shift, b.shift);
    EXPECT_EQ(a.weight_scale, b.weight_scale);
    EXPECT_EQ(a.output_scale, b.output_scale);
    EXPECT_EQ(a.residual_multiplier, b.residual_multiplier);
    EXPECT_EQ(a.residual_shift, b.residual_shift);
  }
  // The fields the comparison above is only meaningful with: the small model has them all.
  EXPECT_TRUE(
      std::any_of(m.layers.begin(), m.layers.end(), [](const QuantizedLayer& l) { return l.residual_shift != 0; }));
  EXPECT_FALSE(m.layers.back().output_scale.empty());
  EXPECT_FALSE(m.layers.front().weight_scale.empty());
  ASSERT_EQ(r.tensors.size(), m.tensors.size());
  for (const auto& [name, t] : m.tensors) {
    ASSERT_EQ(r.tensors.count(name), 1u) << name;
    EXPECT_EQ(r.tensors.at(name).scale, t.scale) << name;
    EXPECT_EQ(r.tensors.at(name).zero_point, t.zero_point) << name;
  }
  EXPECT_EQ(r.provenance, m.provenance);
  EXPECT_EQ(r.provenance.at("method"), "mse");
}

TEST(Int8ModelFile, RejectsTruncatedAndInconsistentFiles) {
  tu::TempDir dir;
  const QuantizedModel m = small_model({8, 4, 4});
  const ModelFile good = make_int8_model_file(m);
  auto expect_error = [&](const ModelFile& f, const std::string& needle) {
    const auto bytes = serialize_model_file(f);
    try {
      int8_model_from_file(parse_model_file(bytes, "m.grcv"));
      ADD_FAILURE() << "accepted a bad file (expected: " << needle << ")";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  {  // truncated on disk
    auto bytes = serialize_model_file(good);
    bytes.resize(bytes.size() / 2);
    std::ofstream(dir / "t.grcv", std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    try {
      load_network(dir / "t.grcv");
      ADD_FAILURE() << "truncated file accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
  }
  ModelFile f = good;
  f.tensors.erase("res2.conv1.multiplier");
  expect_error(f, "missing tensor 'res2.conv1.multiplier'");
  f = good;
  f.tensors["extra"] = f.tensors.at("activation.input.scale");
  expect_error(f, "unexpected tensor 'extra'");
  f = good;
  f.tensors.at("conv2.bias_q").dtype = NpyDtype::f32;
  expect_error(f, "conv2.bias_q' has the wrong dtype");
  f = good;
  {  // scales that no longer match the multipliers
    NpyArray& a = f.tensors.at("activation.conv2.scale");
    double s0;
    std::memcpy(&s0, a.bytes.data(), 8);
    s0 *= 2;
    std::memcpy(a.bytes.data(), &s0, 8);
    expect_error(f, "does not match the scales");
  }
  f = good;
  f.metadata["int8"]["tensors"]["conv2"]["zero_point"] = 7;
  expect_error(f, "follows a ReLU");
  f = good;
  f.metadata["int8"]["tensors"].erase("res4.mid");
  expect_error(f, "res4.mid");
  f = good;
  f.tensors.erase("activation.res4.mid.scale");
  expect_error(f, "missing tensor 'activation.res4.mid.scale'");
  f = good;
  f.metadata["int8"]["version"] = 9;
  expect_error(f, "unsupported int8 format version 9");
  f = good;  // above INT64_MAX: read as int64_t it would wrap to −1, a valid zero point
  f.metadata["int8"]["tensors"]["input"]["zero_point"] = std::numeric_limits<uint64_t>::max();
  expect_error(f, "'zero_point' = 18446744073709551615 is outside [-2147483648, 2147483647]");
  f = good;
  f.metadata["int8"]["tensors"]["input"]["zero_point"] = 3.5;
  expect_error(f, "'zero_point' must be an integer");
  f = good;
  f.tensors.at("conv5.weight_q").bytes[3] = 0x80;  // −128
  expect_error(f, "weight −128");
  f = good;
  f.arch.channels = 16;  // shapes no longer match the architecture
  expect_error(f, "has shape");
  f = good;
  f.kind = ModelKind::float32;
  EXPECT_THROW(int8_model_from_file(f), Error);
}

TEST(Int8Executor, TracksTheFloatModel) {
  for (const Architecture arch : {Architecture{8, 4, 4}, Architecture{4, 3, 4}, Architecture{4, 1, 4}}) {
    SCOPED_TRACE(::testing::Message() << "C " << arch.channels << " n " << arch.input_channels);
    const Tensor x = tu::random_input(arch.input_channels, kSize, kSize, 999);
    const QuantizedModel m = small_model(arch, CalibrationMethod::minmax, &x);
    const ModelWeights w = tu::random_weights(arch, 42);
    const FloatModel fm(w);
    Int8Executor ex(m, k8::int8_kernels(kernels::Isa::scalar), {1, kSize, kSize});
    NetworkOutputs q, f = fm.forward(x);
    ex.run(x, q);
    ASSERT_EQ(q.pos.shape, (Shape{kSize, kSize}));
    for (auto [a, b] : {std::pair{&q.pos, &f.pos}, {&q.cos, &f.cos}, {&q.sin, &f.sin}, {&q.width, &f.width}}) {
      // About one quantization step per layer, 17 layers deep, in a random (untrained) network.
      EXPECT_LT(max_abs_diff(*a, *b), 0.08 * max_abs(*b) + 1e-3);
      double mean = 0;
      for (size_t i = 0; i < a->data.size(); ++i) mean += std::fabs(a->data[i] - b->data[i]);
      EXPECT_LT(mean / double(a->data.size()), 0.015 * max_abs(*b));
    }
  }
}

TEST(Int8Executor, ThreadsAndIsasAreBitExactWithScalar) {
  const Architecture arch{8, 4, 4};
  const QuantizedModel m = small_model(arch);
  const Tensor x = tu::random_input(4, kSize + 4, kSize, 5);  // 36×32: also re-plans
  Int8Executor ref(m, k8::int8_kernels(kernels::Isa::scalar), {1, kSize, kSize});
  NetworkOutputs expect;
  ref.run(x, expect);
  for (kernels::Isa isa : kernels::available_isas())
    for (int threads : {1, 2, 3}) {
      SCOPED_TRACE(::testing::Message() << kernels::isa_name(isa) << " x" << threads);
      Int8Executor ex(m, k8::int8_kernels(isa), {threads, kSize + 4, kSize});
      NetworkOutputs got;
      ex.run(x, got);
      EXPECT_EQ(got.pos.data, expect.pos.data);
      EXPECT_EQ(got.cos.data, expect.cos.data);
      EXPECT_EQ(got.sin.data, expect.sin.data);
      EXPECT_EQ(got.width.data, expect.width.data);
      for (const char* t : {"conv1", "res5", "conv5"}) EXPECT_EQ(ex.activation_bytes(t), ref.activation_bytes(t)) << t;
    }
}

TEST(Int8Executor, KeepIntermediatesGivesEveryTensorAndRejectsBadInput) {
  const Architecture arch{4, 4, 4};
  const Tensor x = tu::random_input(4, kSize, kSize, 3);
  const QuantizedModel m = small_model(arch, CalibrationMethod::minmax, &x);
  const ModelWeights w = tu::random_weights(arch, 42);
  Int8Executor ex(m, k8::int8_kernels(kernels::Isa::scalar), {1, kSize, kSize, true});
  Int8Executor lean(m, k8::int8_kernels(kernels::Isa::scalar), {1, kSize, kSize, false});
  EXPECT_LT(lean.arena_bytes(), ex.arena_bytes());
  NetworkOutputs out;
  ex.run(x, out);
  const auto fa = float_activations(arch, fold_model(w), x);
  for (const auto& name : int8_tensor_names(arch)) {
    const Tensor a = ex.activation(name);
    ASSERT_EQ(a.shape, fa.at(name).shape) << name;
    EXPECT_LT(max_abs_diff(a, fa.at(name)), 0.05 * max_abs(fa.at(name)) + 1e-3) << name;
  }
  Tensor bad = x;
  bad.data[17] = std::nanf("");
  EXPECT_THROW(ex.run(bad, out), Error);
  // On several threads each task checks its own rows: a value in the last row of the last plane is found.
  Int8Executor threaded(m, k8::int8_kernels(kernels::Isa::scalar), {3, kSize, kSize});
  for (float non_finite :
       {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), std::nanf("")}) {
    Tensor last = x;
    last.data.back() = non_finite;
    EXPECT_THROW(threaded.run(last, out), Error);
  }
  threaded.run(x, out);  // a good frame after a refused one runs normally
  NetworkOutputs single;
  lean.run(x, single);
  EXPECT_EQ(out.pos.data, single.pos.data);
  EXPECT_THROW(ex.run(tu::random_input(3, kSize, kSize, 1), out), Error);
  EXPECT_THROW(ex.run(tu::random_input(4, 30, kSize, 1), out), Error);
}

TEST(Int8Network, LoadsThroughLoadNetworkAndHonoursIsa) {
  tu::TempDir dir;
  save_int8_model(dir / "m.grcv", small_model({4, 4, 4}));
  auto net = load_network(dir / "m.grcv", {"scalar", 1});
  EXPECT_NE(net->description().find("int8 scalar x1"), std::string::npos) << net->description();
  NetworkOutputs out;
  net->run(tu::random_input(4, 224, 224, 1), out);
  EXPECT_EQ(out.width.shape, (Shape{224, 224}));
  EXPECT_THROW(load_network(dir / "m.grcv", {"no-such-isa", 1}), Error);
}
