#include <gtest/gtest.h>
#include <cmath>
#include "common/shared_data.hpp"
#include "model/decode/grasp_decoder.hpp"
#include "model/io/reference_weights.hpp"
#include "model/quant/calibration.hpp"
#include "model/quant/calibration_source.hpp"
#include "model/quant/compare.hpp"
#include "model/quant/quantizer.hpp"
using namespace grconv;
namespace tu = grconv::testing;
// Fake-quant float forward: quantize-dequantize the tensors in `q` (per tensor quant) after each layer.
static NetworkOutputs forward(const Architecture& arch, const std::vector<FoldedLayer>& layers, const Tensor& x0, const quant::QuantizedModel& m, const std::set<std::string>& q) {
  auto fq = [&](const std::string& name, Tensor& t) {
    if (!q.count(name)) return;
    const auto& tq = m.tensors.at(name); size_t plane = size_t(t.dim(1) * t.dim(2));
    for (size_t c = 0; c < size_t(t.dim(0)); ++c) { double s = tq.scale[c]; for (size_t j = 0; j < plane; ++j) { float& v = t.data[c*plane+j]; double qq = std::clamp(std::nearbyint(v / s) + tq.zero_point, 0.0, 255.0); v = float(s * (qq - tq.zero_point)); } }
  };
  std::map<std::string, Tensor> t; Tensor x = x0; x.shape = {4, 224, 224}; fq("input", x); t["input"] = x;
  auto graph = quant::int8_graph(arch); NetworkOutputs out;
  for (size_t li = 0; li < graph.size(); ++li) { const auto& g = graph[li];
    if (g.kind == quant::QLayerKind::heads) { Tensor* maps[4] = {&out.pos, &out.cos, &out.sin, &out.width}; for (size_t h = 0; h < 4; ++h) { *maps[h] = run_float_layer(layers.at(li + h), t.at(g.input)); maps[h]->shape = {224, 224}; } break; }
    Tensor y = run_float_layer(layers.at(li), t.at(g.input));
    if (!g.residual.empty()) for (size_t i = 0; i < y.data.size(); ++i) y.data[i] += t.at(g.residual).data[i];
    fq(g.output, y); t[g.output] = std::move(y); }
  return out;
}
TEST(ZZExperiment, Ablation) {
  const auto w = read_weights_npz(tu::shared_path("models/grconvnet3_cornell_rgbd_ch16/weights.npz"));
  const auto folded = fold_model(w);
  quant::FrameSource cornell(tu::shared_path("data/cornell/yoon-dongmin_Cornell-Dataset"), w.arch, "cornell");
  quant::Calibrator cal(w);
  for (size_t i = 5; i < 10; ++i) cal.add_frame(cornell.load(i));
  for (auto method : {quant::CalibrationMethod::mse, quant::CalibrationMethod::minmax}) {
  auto m = quant::quantize_model(w, cal.ranges({method, 0}), {}, {false});
  const Tensor x = cornell.load(3);
  const auto f = forward(w.arch, folded, x, m, {});
  GraspDecoder dec; std::vector<Grasp> a, b; dec.decode(f, a);
  auto report = [&](const std::string& what, const std::set<std::string>& q) {
    auto o = forward(w.arch, folded, x, m, q); dec.decode(o, b); auto c = quant::compare_outputs(f, o); auto g = quant::compare_grasps(a[0], b[0]);
    printf("%s %-10s wmax %.4f wmean %.5f posmax %.4f | len %.2f vs %.2f (%.1f%%) %.1fpx %.1fdeg\n", quant::to_string(method), what.c_str(), c.width.max_abs, c.width.mean_abs, c.pos.max_abs, b[0].length, a[0].length, 100*g.width_rel, g.position_px, g.angle_deg); fflush(stdout); };
  std::set<std::string> all;
  for (const auto& n : quant::int8_tensor_names(w.arch)) { all.insert(n); report(n, {n}); }
  report("ALL", all);
  }
}
