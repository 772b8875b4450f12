#include <gtest/gtest.h>
#include <chrono>
#include <cmath>
#include "common/shared_data.hpp"
#include "kernels/int8/dispatch.hpp"
#include "model/decode/grasp_decoder.hpp"
#include "model/io/npy.hpp"
#include "model/io/reference_weights.hpp"
#include "model/quant/calibration.hpp"
#include "model/quant/calibration_source.hpp"
#include "model/quant/compare.hpp"
#include "model/quant/int8_executor.hpp"
#include "model/quant/quantizer.hpp"
using namespace grconv;
namespace tu = grconv::testing;
using clk = std::chrono::steady_clock;
TEST(ZZExperiment, Methods) {
  const auto w = read_weights_npz(tu::shared_path("models/grconvnet3_cornell_rgbd_ch16/weights.npz"));
  quant::FrameSource cornell(tu::shared_path("data/cornell/yoon-dongmin_Cornell-Dataset"), w.arch, "cornell");
  quant::FrameSource jac(tu::shared_path("data/jacquard/SteveHao74_ggcnn_shahao/Jacquard_Samples/Samples"), w.arch, "jacquard");
  std::vector<Tensor> cx; for (size_t i = 0; i < cornell.size(); ++i) cx.push_back(cornell.load(i));
  auto g = read_npz(tu::shared_path("models/grconvnet3_cornell_rgbd_ch16/golden_0.npz"));
  const Tensor gx = g.at("x").to_float();
  NetworkOutputs gf{g.at("pos").to_float(), g.at("cos").to_float(), g.at("sin").to_float(), g.at("width").to_float()};
  for (Tensor* t : {&gf.pos, &gf.cos, &gf.sin, &gf.width}) t->shape = {224, 224};
  quant::Calibrator cal_a(w), cal_b(w), cal_j(w);
  std::vector<NetworkOutputs> cf(10);
  for (size_t i = 0; i < 10; ++i) cf[i] = (i < 5 ? cal_a : cal_b).add_frame(cx[i]);
  for (size_t i = 0; i < jac.size(); ++i) cal_j.add_frame(jac.load(i));
  for (bool per_channel : {false, true})
  for (auto opt : {quant::CalibrationOptions{quant::CalibrationMethod::minmax, 0}, {quant::CalibrationMethod::percentile, 99.99}, {quant::CalibrationMethod::mse, 0}})
  for (int calset = 0; calset < 2; ++calset) {
    quant::ComparisonSummary sum; GraspDecoder dec; std::vector<Grasp> a, b; int ok = 0, n = 0; double wpx=0,wdeg=0,ww=0; double secs = 0; int runs = 0;
    std::string fails;
    auto eval = [&](quant::Int8Executor& ex, const Tensor& x, const NetworkOutputs& f, const std::string& name) {
      NetworkOutputs q; auto t1 = clk::now(); ex.run(x, q); secs += std::chrono::duration<double>(clk::now()-t1).count(); ++runs;
      sum.add(quant::compare_outputs(f, q)); dec.decode(f, a); dec.decode(q, b);
      if (!a.empty() && !b.empty()) { auto gg = quant::compare_grasps(a[0], b[0]); ++n; bool k = gg.within(2,5,0.1); ok += k; if (!k) { char buf[128]; snprintf(buf, sizeof buf, " %s(%.1fpx %.1fdeg %.0f%%)", name.c_str(), gg.position_px, gg.angle_deg, 100*gg.width_rel); fails += buf; } wpx = std::max(wpx,gg.position_px); wdeg=std::max(wdeg,gg.angle_deg); ww=std::max(ww,gg.width_rel);} };
    quant::QuantizeOptions qo{per_channel};
    if (calset == 0) {
      auto ma = quant::quantize_model(w, cal_a.ranges(opt), {}, qo), mb = quant::quantize_model(w, cal_b.ranges(opt), {}, qo);
      quant::Int8Executor exa(ma, kernels::int8::int8_kernels(kernels::Isa::scalar)), exb(mb, kernels::int8::int8_kernels(kernels::Isa::scalar));
      for (size_t i = 0; i < 10; ++i) eval(i < 5 ? exb : exa, cx[i], cf[i], cornell.name(i));
      eval(exa, gx, gf, "golden");
    } else {
      auto mj = quant::quantize_model(w, cal_j.ranges(opt), {}, qo);
      quant::Int8Executor ex(mj, kernels::int8::int8_kernels(kernels::Isa::scalar));
      for (size_t i = 0; i < 10; ++i) eval(ex, cx[i], cf[i], cornell.name(i));
      eval(ex, gx, gf, "golden");
    }
    printf("%s %s %-10s %.2f: Qcorr min %.4f mean %.4f | max pos %.3f cos %.3f sin %.3f w %.3f | mean pos %.4f cos %.4f sin %.4f w %.4f | ok %d/%d worst %.1fpx %.1fdeg %.1f%% | %.2fs/frame |%s\n",
      calset == 0 ? "2fold" : "jacq ", per_channel ? "perchan" : "pertens", quant::to_string(opt.method), opt.percentile, sum.worst.q_correlation, sum.mean_q_correlation, sum.worst.pos.max_abs, sum.worst.cos.max_abs, sum.worst.sin.max_abs, sum.worst.width.max_abs, sum.worst.pos.mean_abs, sum.worst.cos.mean_abs, sum.worst.sin.mean_abs, sum.worst.width.mean_abs, ok, n, wpx, wdeg, 100*ww, secs/runs, fails.c_str());
    fflush(stdout);
  }
}
