#pragma once
// GR-ConvNet3 training as in the paper and the reference's train_network.py (docs/training.md): Adam
// (lr 1e-3, betas 0.9/0.999), batch 8, the sum of four smooth-L1 losses (β = 1, mean) on pos, cos 2θ,
// sin 2θ and width/112 (S/2 at 224), random rotation {0, 90, 180, 270}° and zoom U(0.5, 1), an epoch = one pass over
// the training images capped at steps_per_epoch batches, validation after every epoch with the rectangle
// metric (top-1 grasp, IoU > 0.25, |Δθ| ≤ 30°, no augmentation), a checkpoint every epoch and resume.
// The result is the project's float model file (the best validation epoch), ready for `grconv quantize`.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/tools/dataset/dataset_split.hpp"
#include "model/runtime/io/grasp_dataset.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv::train {

struct TrainOptions {
  DatasetKind dataset = DatasetKind::cornell;
  std::string root;      // training data (Cornell layout also for synthetic scenes)
  std::string val_root;  // separate validation set (same kind); empty: split `root` with `split`
  SplitOptions split{SplitKind::image, 0.9, 1, 0, 123};
  InputMode mode = InputMode::rgbd;
  int channels = 32;        // C
  int input_size = 224;     // S (training and validation crops)
  int val_input_size = 0;   // validation crop size (0 = input_size): e.g. 224 while training on smaller crops
  double width_norm = 112;  // width target = clip(length, 0, norm)/norm: the reference's S/2 at S = 224
  int epochs = 50;
  int steps_per_epoch = 1000;
  int batch_size = 8;
  double learning_rate = 1e-3;
  // constant (the reference) or cosine: from learning_rate down to min_learning_rate over all epochs' steps,
  // so the last epochs are a settled point rather than one noisy Adam step from the next.
  enum class Schedule { constant, cosine } schedule = Schedule::constant;
  double min_learning_rate = 1e-5;
  double dropout = 0.1;  // before each head while training (reference --use-dropout 1 --dropout-prob 0.1)
  bool augment = true;   // random rotation and zoom
  double zoom_min = 0.5;
  int val_limit = 0;        // validation images per epoch (0 = all)
  int threads = 1;          // LibTorch intra-op threads (1: OpenMP spin-waits badly on a shared, busy machine)
  uint64_t seed = 1;        // initialisation, sampling order, augmentation, dropout
  double time_limit_s = 0;  // > 0: end the running epoch early once training has used this long
  std::string init_model;   // optional float model file to start from (fine-tuning)
  std::string checkpoint_dir;
  bool resume = false;                                   // continue from checkpoint_dir/state.json
  std::string out;                                       // the trained model file (best validation epoch)
  nlohmann::json provenance = nlohmann::json::object();  // e.g. the command line, stored in the model file
};

void validate_train_options(const TrainOptions& options);  // throws grconv::Error

// The learning rate of step `step` (1-based) of epoch `epoch` (1-based) with `steps` steps per epoch.
double scheduled_learning_rate(const TrainOptions& options, int epoch, int step, int steps);

struct StepLosses {
  double total = 0, pos = 0, cos = 0, sin = 0, width = 0;
};

struct EpochRecord {
  int epoch = 0;  // 1-based
  int steps = 0;
  StepLosses train_loss;   // mean over the epoch's steps
  double val_loss = 0;     // mean total loss over the validation images
  double val_success = 0;  // rectangle-metric success rate
  int val_images = 0;
  double seconds = 0;  // wall time of the epoch (training + validation)
};

struct TrainProgress {
  int epoch = 0, epochs = 0, step = 0, steps = 0;
  StepLosses loss;  // running mean of the epoch so far
  double seconds_per_step = 0;
  const EpochRecord* finished = nullptr;  // set once per epoch, after validation
  bool best = false;                      // finished epoch is the best so far
};
using ProgressSink = std::function<void(const TrainProgress&)>;

struct TrainResult {
  std::vector<EpochRecord> history;
  int best_epoch = 0;
  double best_success = -1;
  double seconds = 0;  // wall time of this run (not counting earlier runs before a resume)
  int train_images = 0, val_images = 0, skipped_images = 0;
};

TrainResult train_model(const TrainOptions& options, const ProgressSink& progress = {});

// One line for logs: "epoch 3/20 step 120/999 loss 0.0312 (pos 0.0101 cos 0.0089 sin 0.0050 width 0.0072) 1.31 s/step"
std::string format_progress(const TrainProgress& p);

}  // namespace grconv::train
