// grconv train: GR-ConvNet3 training with LibTorch (optional component, -DGRCONV_WITH_TRAINING=ON).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "grconv/command.hpp"
#include "model/base/error.hpp"

#ifdef GRCONV_HAVE_TRAINING
#include "model/tools/synth/scene_generator.hpp"
#include "model/tools/train/trainer.hpp"
#endif

namespace grconv::cli {
namespace {

#ifdef GRCONV_HAVE_TRAINING

struct TrainArgs {
  train::TrainOptions options;
  std::string dataset = "cornell", mode = "rgbd", split = "image";
  double time_limit_min = 0;
  uint64_t synth_seed = 0;
  int synth_count = 0;
  std::string command_line;
};

// Synthetic scenes are trained from a Cornell-layout folder; --synth-count renders it first when it is empty.
void prepare_synthetic(const TrainArgs& args) {
  namespace fs = std::filesystem;
  if (args.synth_count <= 0) return;
  const std::string& root = args.options.root;
  std::error_code ec;
  bool has_scenes = false;
  if (fs::is_directory(root, ec))
    for (const auto& e : fs::directory_iterator(root, ec))
      has_scenes = has_scenes || e.path().filename().string().ends_with("cpos.txt");
  if (has_scenes) {
    std::fprintf(stderr, "train: %s already holds scenes; not regenerating\n", root.c_str());
    return;
  }
  const synth::SceneGenerator generator(args.synth_seed);
  fs::create_directories(root);
  synth::write_scene_camera((fs::path(root) / "camera.json").string(), generator.config().camera);
  RgbdFrame frame;
  std::vector<synth::SceneGrasp> grasps;
  for (int i = 0; i < args.synth_count; ++i) {
    generator.render(i, frame, &grasps);
    synth::write_cornell_scene(root, i, frame.rgb, frame.depth, grasps);
    if (isatty(STDERR_FILENO))
      std::fprintf(stderr, "\rtrain: rendering synthetic scenes %d/%d", i + 1, args.synth_count);
  }
  std::fprintf(stderr, "%strain: rendered %d synthetic scenes (seed %llu) into %s\n", isatty(STDERR_FILENO) ? "\n" : "",
               args.synth_count, static_cast<unsigned long long>(args.synth_seed), root.c_str());
}

void print_progress(const train::TrainProgress& p, bool tty) {
  if (p.finished) {
    const auto& r = *p.finished;
    std::fprintf(stderr,
                 "%sepoch %d/%d: %d steps, loss %.4f (pos %.4f cos %.4f sin %.4f width %.4f), val loss %.4f, "
                 "val success %.1f%% of %d, %.0f s%s\n",
                 tty ? "\r\033[K" : "", r.epoch, p.epochs, r.steps, r.train_loss.total, r.train_loss.pos,
                 r.train_loss.cos, r.train_loss.sin, r.train_loss.width, r.val_loss, 100.0 * r.val_success,
                 r.val_images, r.seconds, p.best ? " [best]" : "");
    return;
  }
  if (tty) {
    constexpr int kWidth = 24;
    const int filled = p.steps > 0 ? kWidth * p.step / p.steps : 0;
    const double eta = p.seconds_per_step * (p.steps - p.step);
    std::fprintf(stderr, "\r\033[K[%s%s] %s ETA %.0f s", std::string(size_t(filled), '#').c_str(),
                 std::string(size_t(kWidth - filled), '.').c_str(), train::format_progress(p).c_str(), eta);
  } else if (p.step == 1 || p.step % std::max(1, p.steps / 10) == 0) {
    std::fprintf(stderr, "%s\n", train::format_progress(p).c_str());
  }
}

void run_train(TrainArgs& args) {
  train::TrainOptions& o = args.options;
  if (args.dataset == "synthetic") {
    o.dataset = DatasetKind::cornell;
    prepare_synthetic(args);
  } else {
    o.dataset = parse_dataset_kind(args.dataset);
    if (args.synth_count > 0) throw Error("--synth-count only applies to --dataset synthetic");
  }
  o.mode = args.mode == "rgbd"    ? InputMode::rgbd
           : args.mode == "depth" ? InputMode::depth
           : args.mode == "rgb"   ? InputMode::rgb
                                  : throw Error("--input must be rgbd, depth or rgb");
  o.split.kind = parse_split_kind(args.split);
  o.time_limit_s = args.time_limit_min * 60.0;
  o.provenance = {{"command", args.command_line}, {"dataset_flag", args.dataset}};
  if (args.dataset == "synthetic") o.provenance["synthetic"] = {{"seed", args.synth_seed}, {"count", args.synth_count}};
  const bool tty = isatty(STDERR_FILENO);
  const train::TrainResult r = train::train_model(o, [tty](const train::TrainProgress& p) { print_progress(p, tty); });
  std::fprintf(stderr,
               "train: %d training / %d validation images (%d skipped), best epoch %d: val success %.1f%%, "
               "%.0f s; wrote %s\n",
               r.train_images, r.val_images, r.skipped_images, r.best_epoch, 100.0 * r.best_success, r.seconds,
               o.out.c_str());
}

void add_train(CLI::App& root) {
  auto args = std::make_shared<TrainArgs>();
  train::TrainOptions& o = args->options;
  auto* cmd = root.add_subcommand("train", "Train GR-ConvNet3 (LibTorch) and write a float model file");
  cmd->add_option("--dataset", args->dataset, "cornell | jacquard | synthetic (a grconv synth folder)")
      ->check(CLI::IsMember({"cornell", "jacquard", "synthetic"}));
  cmd->add_option("--root", o.root, "Training data folder")->required();
  cmd->add_option("--val-root", o.val_root, "Separate validation folder (default: split --root)");
  cmd->add_option("--split", args->split, "Split of --root: image (image-wise) | object (object-wise)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--train-fraction", o.split.train_fraction, "Training share of the split")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--split-seed", o.split.seed, "Shuffle seed of the split (reference --random-seed)");
  cmd->add_option("--input", args->mode, "Network input: rgbd | depth | rgb")
      ->check(CLI::IsMember({"rgbd", "depth", "rgb"}));
  cmd->add_option("--channels", o.channels, "Channel size C (paper 32)")->check(CLI::Range(1, 256));
  cmd->add_option("--input-size", o.input_size, "Training crop size S (multiple of 4)");
  cmd->add_option("--val-input-size", o.val_input_size, "Validation crop size (default: --input-size)");
  cmd->add_option("--width-norm", o.width_norm, "Width target = clip(length, 0, N)/N px (reference: 112 = 224/2)");
  cmd->add_option("--epochs", o.epochs, "Epochs");
  cmd->add_option("--steps-per-epoch", o.steps_per_epoch, "Most batches per epoch (reference 1000)");
  cmd->add_option("--batch-size", o.batch_size, "Batch size");
  cmd->add_option("--lr", o.learning_rate, "Adam learning rate");
  cmd->add_option("--lr-schedule", o.schedule, "constant (the reference) or cosine (down to --lr-min over the run)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, train::TrainOptions::Schedule>{
          {"constant", train::TrainOptions::Schedule::constant}, {"cosine", train::TrainOptions::Schedule::cosine}}));
  cmd->add_option("--lr-min", o.min_learning_rate, "Last learning rate of the cosine schedule");
  cmd->add_option("--dropout", o.dropout, "Dropout probability before the heads (0 = off)");
  cmd->add_flag("!--no-augment", o.augment, "No random rotation / zoom");
  cmd->add_option("--zoom-min", o.zoom_min, "Smallest random zoom factor");
  cmd->add_option("--val-limit", o.val_limit, "Validation images per epoch (0 = all)");
  cmd->add_option("--threads", o.threads, "LibTorch threads")->check(CLI::Range(1, 256));
  cmd->add_option("--seed", o.seed, "Seed of initialisation, sampling, augmentation and dropout");
  cmd->add_option("--time-limit", args->time_limit_min, "Stop after this many minutes (ends the running epoch)");
  cmd->add_option("--init", o.init_model, "Start from this float model file");
  cmd->add_option("--checkpoints", o.checkpoint_dir, "Checkpoint folder (one per epoch, state.json)");
  cmd->add_flag("--resume", o.resume, "Continue from --checkpoints");
  cmd->add_option("--out", o.out, "Trained model file (best validation epoch)")->required();
  cmd->add_option("--synth-seed", args->synth_seed, "Synthetic: seed of the scenes rendered into an empty --root");
  cmd->add_option("--synth-count", args->synth_count, "Synthetic: number of scenes to render into an empty --root");
  cmd->callback([args, cmd] {
    args->command_line = "grconv train";
    for (const CLI::Option* opt : cmd->get_options())
      if (opt->count() > 0 && opt->get_name() != "--help") {
        args->command_line += " " + opt->get_name();
        if (opt->get_expected_min() > 0)
          for (const auto& v : opt->results()) args->command_line += " " + v;
      }
    run_train(*args);
  });
}

#else  // training not built

void add_train(CLI::App& root) {
  auto* cmd = root.add_subcommand("train", "Train GR-ConvNet3 (not built: needs -DGRCONV_WITH_TRAINING=ON)");
  cmd->allow_extras();
  cmd->callback([] {
    throw Error(
        "training was not built into this grconv: install LibTorch with `GRCONV_INSTALL_TRAINING=1 "
        "scripts/setup.sh` and configure with `cmake -DGRCONV_WITH_TRAINING=ON`");
  });
}

#endif

}  // namespace
GRCONV_REGISTER_COMMAND(add_train);
}  // namespace grconv::cli
