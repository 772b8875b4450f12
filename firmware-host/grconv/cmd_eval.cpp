// grconv eval: the rectangle metric over a Cornell or Jacquard folder, as the reference's evaluate.py
// (one 224 sample per image, no augmentation, top-N grasps, IoU > 0.25 and |Δθ| ≤ 30°).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "grconv/command.hpp"
#include "model/base/error.hpp"
#include "model/tools/dataset/dataset_split.hpp"
#include "model/runtime/decode/grasp_json.hpp"
#include "model/runtime/decode/trained_width_scale.hpp"
#include "model/runtime/decode/grasp_overlay.hpp"
#include "model/tools/metric/evaluation.hpp"
#include "model/runtime/network.hpp"
#include "model/base/paths.hpp"

namespace grconv::cli {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::string model, dataset, root, json, csv, failures, decode = "parity", split = "all", isa = "auto";
  int fold = 0, folds = 1, grasps = 1, threads = 1;
  unsigned seed = 123;
  double train_fraction = 0.9, iou_threshold = 0.25;
  float width_scale = 0;
  bool lenient_gt = false;
};

void progress_bar(size_t done, size_t total, int correct, double elapsed_s) {
  const int width = 30;
  const int filled = total ? int(double(width) * double(done) / double(total)) : width;
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu  success %d  %.1fs", filled, "##############################",
               width - filled, "", done, total, correct, elapsed_s);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void run_eval(const EvalArgs& args) {
  const std::string model_path = args.model.empty() ? default_model_path() : args.model;
  auto network = load_network(model_path, {args.isa, args.threads});
  const GraspDataset dataset(parse_dataset_kind(args.dataset), args.root);
  SplitOptions so;
  so.kind = parse_split_kind(args.split);
  so.fold = args.fold;
  so.folds = args.folds;
  so.seed = args.seed;
  so.train_fraction = args.train_fraction;
  const DatasetSplit split = make_split(dataset, so);
  if (split.test.empty()) throw Error("the split leaves no image to evaluate");
  EvalOptions eo;
  eo.decode = parse_decode_mode(args.decode);
  eo.grasps = args.grasps;
  eo.iou_threshold = args.iou_threshold;
  // corrected: the widths at the model's own training scale when its file records one (trained_width_scale.hpp).
  DecodeOptions model_decode;
  model_decode.mode = eo.decode;
  model_decode.width_scale = args.width_scale;
  eo.width_scale = decode_options_for_model(model_decode, model_path).width_scale;
  eo.strict_ground_truth = !args.lenient_gt;
  if (!args.failures.empty()) fs::create_directories(args.failures);

  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  int correct = 0;
  auto on_image = [&](size_t done, size_t total, const ImageResult& r, const EvalImageContext& ctx) {
    if (r.skipped) {
      if (tty) std::fputc('\n', stderr);
      std::fprintf(stderr, "grconv eval: skipping %s: %s\n", r.id.c_str(), r.skip_reason.c_str());
    }
    correct += r.success ? 1 : 0;
    if (!args.failures.empty() && !r.skipped && !r.success && ctx.example && !ctx.example->frame.rgb.empty()) {
      const CropWindow& c = ctx.example->crop;
      const cv::Mat view = ctx.example->frame.rgb(cv::Rect(c.left, c.top, c.size, c.size));
      const cv::Mat img = draw_grasp_overlay(view, ctx.decoder->quality_map(), r.detections, &ctx.example->gt);
      cv::imwrite(args.failures + "/" + r.id + ".png", img);
    }
    if (tty)
      progress_bar(done, total, correct, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  const EvalSummary summary = evaluate_dataset(*network, dataset, split.test, eo, on_image);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json per_image = nlohmann::json::array();
  for (const auto& r : summary.images) {
    nlohmann::json j = {{"id", r.id}, {"file", r.grasp_file}, {"index", r.index}};
    if (r.skipped) {
      j["skipped"] = true;
      j["reason"] = r.skip_reason;
    } else {
      j["success"] = r.success;
      j["best_iou"] = r.best_iou;
      j["n_detected"] = r.detections.size();
      j["n_gt"] = r.n_gt;
      j["crop"] = {{"top", r.crop.top}, {"left", r.crop.left}, {"size", r.crop.size}};
      j["top_grasp"] = r.detections.empty() ? nlohmann::json(nullptr) : grasp_to_json(r.detections[0]);
      j["grasps"] = grasps_to_json(r.detections);
    }
    per_image.push_back(j);
  }
  const nlohmann::json report = {{"n", summary.n},
                                 {"correct", summary.correct},
                                 {"success_rate", summary.success_rate},
                                 {"skipped", summary.skipped},
                                 {"dataset", args.dataset},
                                 {"root", args.root},
                                 {"model", model_path},
                                 {"network", network->description()},
                                 {"decode", to_string(eo.decode)},
                                 {"width_scale", eo.width_scale > 0                ? double(eo.width_scale)
                                                 : eo.decode == DecodeMode::parity ? 150.0
                                                                                   : 112.0},
                                 {"grasps", eo.grasps},
                                 {"iou_threshold", eo.iou_threshold},
                                 {"split",
                                  {{"kind", to_string(so.kind)},
                                   {"fold", so.fold},
                                   {"folds", so.folds},
                                   {"seed", so.seed},
                                   {"train_fraction", so.train_fraction},
                                   {"train_images", split.train.size()}}},
                                 {"seconds", seconds},
                                 {"per_image", per_image}};
  if (!args.json.empty()) {
    const fs::path p(args.json);
    if (p.has_parent_path()) fs::create_directories(p.parent_path());
    std::ofstream out(args.json);
    if (!out) throw Error(args.json + ": cannot write");
    out << report.dump(1) << "\n";
  }
  const std::string csv = !args.csv.empty()    ? args.csv
                          : !args.json.empty() ? fs::path(args.json).replace_extension(".csv").string()
                                               : std::string();
  if (!csv.empty()) {
    std::ofstream out(csv);
    if (!out) throw Error(csv + ": cannot write");
    out << "file,grasps_found,best_iou,success\n";
    for (const auto& r : summary.images) {
      out << csv_field(r.grasp_file) << ',';
      if (r.skipped) out << ",,skipped\n";
      else out << r.detections.size() << ',' << r.best_iou << ',' << (r.success ? 1 : 0) << '\n';
    }
  }
  std::fprintf(stderr, "grconv eval: %s %s, %s decoding: %d/%d = %.4f (%d skipped), %.1f s\n", args.dataset.c_str(),
               to_string(so.kind), to_string(eo.decode), summary.correct, summary.n, summary.success_rate,
               summary.skipped, seconds);
}

void add_eval(CLI::App& root) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = root.add_subcommand("eval", "Rectangle-metric evaluation on a Cornell or Jacquard folder");
  cmd->add_option("--model", a->model, "Model file (default: the bundled default model)");
  cmd->add_option("--dataset", a->dataset, "cornell or jacquard")->required();
  cmd->add_option("--root", a->root, "Dataset folder")->required();
  cmd->add_option("--json", a->json, "Summary JSON {n, success_rate, per_image, ...}");
  cmd->add_option("--csv", a->csv, "Per-image CSV (default: the JSON path with .csv)");
  cmd->add_option("--failures", a->failures, "Folder for overlay images of the failed images");
  cmd->add_option("--decode", a->decode, "parity (default) or corrected");
  cmd->add_option(
         "--width-scale", a->width_scale,
         "Pixels per unit of the width map (default: parity 150; corrected the model's training scale, else S/2)")
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--split", a->split, "all (default: every image), image or object");
  cmd->add_option("--folds", a->folds, "Cross-validation folds (1: one split at --train-fraction)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--fold", a->fold, "Which fold is the test set (0-based)")->check(CLI::Range(0, 99));
  cmd->add_option("--train-fraction", a->train_fraction, "Training share when --folds is 1 (reference: 0.9)");
  cmd->add_option("--seed", a->seed, "Shuffle seed (the reference's --random-seed 123)");
  cmd->add_option("--grasps", a->grasps, "Detections per image (a success needs one to match)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--iou-threshold", a->iou_threshold, "IoU needed (strictly more), default 0.25");
  cmd->add_flag("--lenient-gt", a->lenient_gt,
                "Drop malformed rectangles like the reference instead of skipping the image");
  cmd->add_option("--isa", a->isa, "Kernel ISA for int8 models");
  cmd->add_option("--threads", a->threads, "Worker threads")->check(CLI::Range(1, 64));
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_eval);
}  // namespace grconv::cli
