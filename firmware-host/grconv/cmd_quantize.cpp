// grconv quantize: float model + calibration frames → int8 model file (docs/quantization.md). With --eval,
// also compares float and int8 on other frames (per-map errors, Q correlation, top-grasp agreement).
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "grconv/command.hpp"
#include "model/base/error.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/decode/trained_width_scale.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/tools/io/reference_weights.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/tools/quant/calibration_source.hpp"
#include "model/tools/quant/compare.hpp"
#include "model/runtime/quant/int8_model_file.hpp"
#include "model/runtime/quant/int8_network.hpp"
#include "model/tools/quant/quantizer.hpp"

namespace grconv::cli {
namespace {

struct QuantizeArgs {
  std::string model, calib, out, method = "mse", calib_kind = "auto", eval, eval_kind = "auto", isa = "auto";
  std::string activation_scales = "tensor";
  double percentile = 99.99;
  int max_frames = 0, threads = 1;
};

// A one-line progress bar on stderr, only when stderr is a terminal (logs stay clean).
class Progress {
 public:
  Progress(const char* what, size_t total) : what_(what), total_(total), tty_(::isatty(2) == 1) {}
  void step(size_t done, const std::string& item) const {
    if (!tty_) return;
    const int width = 30, filled = total_ ? int(double(done) / double(total_) * width) : width;
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %-24.24s", what_, std::string(size_t(filled), '#').c_str(),
                 std::string(size_t(width - filled), '.').c_str(), done, total_, item.c_str());
    if (done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  const char* what_;
  size_t total_;
  bool tty_;
};

ModelWeights load_float_model(const std::string& path) {
  if (path.ends_with(".npz")) return read_weights_npz(path);
  return load_float_weights(path);
}

void run_eval(const QuantizeArgs& args, const ModelWeights& weights, const std::string& int8_path) {
  const FloatModel float_model(weights);
  auto int8 = load_network(int8_path, {args.isa, args.threads});
  quant::FrameSource frames(args.eval, weights.arch, args.eval_kind);
  quant::ComparisonSummary summary;
  DecodeOptions corrected_options;
  corrected_options.mode = DecodeMode::corrected;
  corrected_options = decode_options_for_model(corrected_options, int8_path);
  GraspDecoder parity, corrected(corrected_options);
  std::vector<Grasp> gf, gq;
  int agree[2] = {0, 0}, judged[2] = {0, 0};
  std::string lines;
  const Progress progress("evaluating", frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const Tensor x = frames.load(i);
    const NetworkOutputs f = float_model.forward(x);
    NetworkOutputs q;
    int8->run(x, q);
    const auto c = quant::compare_outputs(f, q);
    summary.add(c);
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.5f | %.4f |", frames.name(i).c_str(), c.q_correlation, c.pos.max_abs);
    lines += line;
    for (int mode = 0; mode < 2; ++mode) {
      (mode == 0 ? parity : corrected).decode(f, gf);
      (mode == 0 ? parity : corrected).decode(q, gq);
      if (gf.empty() || gq.empty()) {
        lines += gf.empty() && gq.empty() ? " no grasp in either |" : " grasp in only one |";
        continue;
      }
      const auto a = quant::compare_grasps(gf[0], gq[0]);
      const bool wrap = mode == 0 && quant::angle_straddles_wrap(f, gf[0].row, gf[0].col);
      const bool ok = a.position_px <= 2.0 && a.width_rel <= 0.10 && (wrap || a.angle_deg <= 5.0);
      ++judged[mode];
      agree[mode] += ok;
      std::snprintf(line, sizeof line, " %.1f px, %.1f°%s, %.1f %% %s |", a.position_px, a.angle_deg,
                    wrap ? " (wrap)" : "", 100 * a.width_rel, ok ? "ok" : "DIFFERS");
      lines += line;
    }
    lines += "\n";
    progress.step(i + 1, frames.name(i));
  }
  std::printf("int8 vs float on %s (%s, %zu frames, %s):\n\n%s\n", args.eval.c_str(), quant::to_string(frames.kind()),
              frames.size(), int8->description().c_str(), summary.table().c_str());
  std::printf(
      "| frame | Q corr | pos max err | top grasp Δ (reference decoder) | top grasp Δ (corrected decoder) |\n"
      "|---|---|---|---|---|\n%s",
      lines.c_str());
  std::printf(
      "\ntop grasp within 2 px / 5° / 10 %% width: reference decoder %d of %d, corrected decoder %d of %d "
      "((wrap): the float angle straddles ±90° there, the reference blur is ill-conditioned; angle not judged)\n",
      agree[0], judged[0], agree[1], judged[1]);
}

void run_quantize(const QuantizeArgs& args) {
  const ModelWeights weights = load_float_model(args.model);
  quant::FrameSource frames(args.calib, weights.arch, args.calib_kind, args.max_frames);
  quant::Calibrator calibrator(weights);
  const Progress progress("calibrating", frames.size());
  nlohmann::json items = nlohmann::json::array();
  for (size_t i = 0; i < frames.size(); ++i) {
    calibrator.add_frame(frames.load(i));
    items.push_back(frames.name(i));
    progress.step(i + 1, frames.name(i));
  }
  quant::CalibrationOptions options;
  options.method = quant::parse_calibration_method(args.method);
  options.percentile = args.percentile;
  nlohmann::json provenance = {
      {"method", args.method},
      {"source", std::filesystem::absolute(args.calib).lexically_normal().string()},
      {"source_kind", quant::to_string(frames.kind())},
      {"frames", frames.size()},
      {"items", items},
      {"float_model", args.model},
      {"float_model_crc32", model_file_hash(args.model)},
      {"tool", "grconv quantize"},
  };
  if (options.method == quant::CalibrationMethod::percentile) provenance["percentile"] = args.percentile;
  quant::QuantizeOptions qopt;
  qopt.per_channel_activations = args.activation_scales == "channel";
  quant::QuantizedModel model = quant::quantize_model(weights, calibrator.ranges(options), provenance, qopt);
  // The width scale the float model was trained at, so the int8 file decodes its widths the same way.
  if (!args.model.ends_with(".npz"))
    if (const float n = trained_width_scale(read_model_file(args.model).metadata); n > 0)
      model.decode = {{"width_scale", n}};
  quant::save_int8_model(args.out, model);
  std::fprintf(stderr, "grconv quantize: %s -> %s: int8 GR-ConvNet3 C=%d n=%d, %s calibration on %zu %s frame(s)\n",
               args.model.c_str(), args.out.c_str(), weights.arch.channels, weights.arch.input_channels,
               args.method.c_str(), frames.size(), quant::to_string(frames.kind()));
  if (!args.eval.empty()) run_eval(args, weights, args.out);
}

void add_quantize(CLI::App& root) {
  auto args = std::make_shared<QuantizeArgs>();
  auto* cmd = root.add_subcommand("quantize", "Calibrate a float model on frames and write an int8 model file");
  cmd->add_option("--model", args->model, "Float model file (or a weights .npz of state_dict entries)")->required();
  cmd->add_option("--calib", args->calib,
                  "Calibration frames: a folder of .npy/.npz inputs, or a Cornell/Jacquard folder")
      ->required();
  cmd->add_option("--out", args->out, "int8 model file to write")->required();
  cmd->add_option("--method", args->method, "Range method: mse (default), percentile, minmax")
      ->check(CLI::IsMember({"mse", "percentile", "minmax"}));
  cmd->add_option("--percentile", args->percentile, "Percentile for --method percentile (default 99.99)")
      ->check(CLI::Range(50.0, 100.0));
  cmd->add_option("--activation-scales", args->activation_scales,
                  "Activation scales per tensor (default) or per channel (folded into the next layer's weights)")
      ->check(CLI::IsMember({"tensor", "channel"}));
  cmd->add_option("--calib-kind", args->calib_kind, "auto, npy, cornell, jacquard")
      ->check(CLI::IsMember({"auto", "npy", "cornell", "jacquard"}));
  cmd->add_option("--max-frames", args->max_frames, "Use at most N calibration frames (evenly spaced)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--eval", args->eval, "Afterwards compare float and int8 on the frames in this folder");
  cmd->add_option("--eval-kind", args->eval_kind, "auto, npy, cornell, jacquard")
      ->check(CLI::IsMember({"auto", "npy", "cornell", "jacquard"}));
  cmd->add_option("--isa", args->isa, "Kernel ISA for --eval (auto, scalar, avx2, avxvnni, avx512vnni)");
  cmd->add_option("--threads", args->threads, "Worker threads for --eval")->check(CLI::Range(1, 64));
  cmd->callback([args] { run_quantize(*args); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_quantize);
}  // namespace grconv::cli
