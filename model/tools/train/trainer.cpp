#include "model/tools/train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <torch/torch.h>

#include "model/base/error.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/tools/dataset/dataset_record.hpp"
#include "model/tools/metric/rectangle_metric.hpp"
#include "model/tools/synth/scene_random.hpp"
#include "model/tools/train/grconv_net.hpp"
#include "model/tools/train/training_samples.hpp"

namespace grconv::train {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string epoch_stem(int epoch) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "epoch_%02d", epoch);
  return buf;
}

nlohmann::json to_json(const StepLosses& l) {
  return {{"total", l.total}, {"pos", l.pos}, {"cos", l.cos}, {"sin", l.sin}, {"width", l.width}};
}
StepLosses losses_from_json(const nlohmann::json& j) {
  return {j.at("total").get<double>(), j.at("pos").get<double>(), j.at("cos").get<double>(), j.at("sin").get<double>(),
          j.at("width").get<double>()};
}
nlohmann::json to_json(const EpochRecord& r) {
  return {{"epoch", r.epoch},
          {"steps", r.steps},
          {"train_loss", to_json(r.train_loss)},
          {"val_loss", r.val_loss},
          {"val_success", r.val_success},
          {"val_images", r.val_images},
          {"seconds", r.seconds}};
}
EpochRecord record_from_json(const nlohmann::json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch").get<int>();
  r.steps = j.at("steps").get<int>();
  r.train_loss = losses_from_json(j.at("train_loss"));
  r.val_loss = j.at("val_loss").get<double>();
  r.val_success = j.at("val_success").get<double>();
  r.val_images = j.at("val_images").get<int>();
  r.seconds = j.at("seconds").get<double>();
  return r;
}

// The settings a checkpoint must share with the run that resumes it.
nlohmann::json architecture_json(const TrainOptions& o) {
  return {{"channels", o.channels}, {"mode", to_string(o.mode)}, {"input_size", o.input_size}};
}

nlohmann::json options_json(const TrainOptions& o) {
  return {{"dataset", to_string(o.dataset)},
          {"root", o.root},
          {"val_root", o.val_root},
          {"split", to_string(o.split.kind)},
          {"train_fraction", o.split.train_fraction},
          {"split_seed", o.split.seed},
          {"mode", to_string(o.mode)},
          {"channels", o.channels},
          {"input_size", o.input_size},
          {"val_input_size", o.val_input_size > 0 ? o.val_input_size : o.input_size},
          {"width_norm", o.width_norm},
          {"epochs", o.epochs},
          {"steps_per_epoch", o.steps_per_epoch},
          {"batch_size", o.batch_size},
          {"learning_rate", o.learning_rate},
          {"lr_schedule", o.schedule == TrainOptions::Schedule::cosine ? "cosine" : "constant"},
          {"min_learning_rate", o.min_learning_rate},
          {"optimizer", "adam"},
          {"loss", "sum of smooth_l1 (beta 1, mean) on pos, cos2θ, sin2θ, width/width_norm"},
          {"dropout", o.dropout},
          {"augment", o.augment ? "rotation {0,90,180,270}°, zoom U(" + std::to_string(o.zoom_min) + ", 1)" : "none"},
          {"val_limit", o.val_limit},
          {"threads", o.threads},
          {"seed", o.seed},
          {"init_model", o.init_model}};
}

// What a decoder needs to read this model's maps back: the width target's scale (trained_width_scale.hpp).
nlohmann::json decode_json(const TrainOptions& o) { return {{"width_scale", o.width_norm}}; }

void write_json_atomically(const fs::path& path, const nlohmann::json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

struct Batch {
  torch::Tensor x, pos, cos, sin, width;
  std::vector<GraspRectangles> gt;
};

// Copies a [rows, cols] (or [n, rows, cols]) grconv::Tensor into slot b of a [B, ...] torch tensor.
void put(torch::Tensor& dst, int64_t b, const Tensor& src) {
  std::memcpy(dst[b].data_ptr<float>(), src.ptr(), sizeof(float) * size_t(src.numel()));
}

Tensor head_map(const torch::Tensor& t, int64_t b) {
  const torch::Tensor c = t[b][0].contiguous();
  Tensor out({c.size(0), c.size(1)});
  std::memcpy(out.ptr(), c.data_ptr<float>(), sizeof(float) * size_t(out.numel()));
  return out;
}

class BatchBuilder {
 public:
  BatchBuilder(const GraspDataset& dataset, InputMode mode, int size, double width_norm)
      : dataset_(dataset), maker_(dataset, mode, width_norm), channels_(input_channels(mode)), size_(size) {}

  // Fills up to `count` examples taken from `order` starting at *cursor; unreadable examples are skipped
  // (counted in `skipped`). Returns false when `order` ran out before any example was made.
  bool fill(const std::vector<size_t>& order, size_t& cursor, int count, synth::SceneRandom* rng, double zoom_min,
            Batch& batch, int& skipped) {
    std::vector<std::pair<Tensor, GraspTargets>> samples;
    batch.gt.clear();
    while (int(samples.size()) < count && cursor < order.size()) {
      Augmentation aug;
      if (rng) {
        aug.quarter_turns = rng->integer(0, 3);
        aug.zoom = rng->uniform(zoom_min, 1.0);
      }
      Tensor input;
      GraspTargets targets;
      GraspRectangles gt;
      const size_t index = order[cursor++];
      try {
        maker_.make(index, aug, input, targets, gt);
      } catch (const Error& e) {
        ++skipped;
        if (warned_++ < 5) std::fprintf(stderr, "train: skipping %s: %s\n", dataset_.item(index).id.c_str(), e.what());
        continue;
      }
      samples.emplace_back(std::move(input), std::move(targets));
      batch.gt.push_back(std::move(gt));
    }
    if (samples.empty()) return false;
    const int64_t b = int64_t(samples.size());
    batch.x = torch::empty({b, channels_, size_, size_});
    batch.pos = torch::empty({b, 1, size_, size_});
    batch.cos = torch::empty_like(batch.pos);
    batch.sin = torch::empty_like(batch.pos);
    batch.width = torch::empty_like(batch.pos);
    for (int64_t i = 0; i < b; ++i) {
      put(batch.x, i, samples[size_t(i)].first);
      put(batch.pos, i, samples[size_t(i)].second.pos);
      put(batch.cos, i, samples[size_t(i)].second.cos);
      put(batch.sin, i, samples[size_t(i)].second.sin);
      put(batch.width, i, samples[size_t(i)].second.width);
    }
    return true;
  }

 private:
  const GraspDataset& dataset_;
  SampleMaker maker_;
  int64_t channels_, size_;
  int warned_ = 0;
};

struct LossTerms {
  torch::Tensor total;
  StepLosses values;
};

LossTerms compute_loss(const std::array<torch::Tensor, 4>& out, const Batch& batch) {
  const torch::Tensor lp = torch::smooth_l1_loss(out[0], batch.pos);
  const torch::Tensor lc = torch::smooth_l1_loss(out[1], batch.cos);
  const torch::Tensor ls = torch::smooth_l1_loss(out[2], batch.sin);
  const torch::Tensor lw = torch::smooth_l1_loss(out[3], batch.width);
  LossTerms t;
  t.total = lp + lc + ls + lw;
  t.values = {t.total.item<double>(), lp.item<double>(), lc.item<double>(), ls.item<double>(), lw.item<double>()};
  return t;
}

struct Validation {
  double success = 0, loss = 0;
  int images = 0;
};

Validation validate(GrConvNet& net, const GraspDataset& dataset, const std::vector<size_t>& indices, InputMode mode,
                    int size, double width_norm, int batch_size, int& skipped) {
  torch::NoGradGuard no_grad;
  net->eval();
  BatchBuilder builder(dataset, mode, size, width_norm);
  GraspDecoder decoder(DecodeOptions{}, size, size);
  std::vector<Grasp> grasps;
  Validation v;
  int correct = 0;
  size_t cursor = 0;
  Batch batch;
  while (builder.fill(indices, cursor, batch_size, nullptr, 1.0, batch, skipped)) {
    const auto out = net->forward(batch.x);
    for (int64_t b = 0; b < batch.x.size(0); ++b) {
      NetworkOutputs maps{head_map(out[0], b), head_map(out[1], b), head_map(out[2], b), head_map(out[3], b)};
      decoder.decode(maps, grasps);
      correct += match_detections(grasps, batch.gt[size_t(b)]).success ? 1 : 0;
      Batch one{batch.x.narrow(0, b, 1),   batch.pos.narrow(0, b, 1),   batch.cos.narrow(0, b, 1),
                batch.sin.narrow(0, b, 1), batch.width.narrow(0, b, 1), {}};
      v.loss += compute_loss({out[0].narrow(0, b, 1), out[1].narrow(0, b, 1), out[2].narrow(0, b, 1),
                              out[3].narrow(0, b, 1)},
                             one)
                    .values.total;
      ++v.images;
    }
  }
  if (v.images > 0) {
    v.success = double(correct) / v.images;
    v.loss /= v.images;
  }
  net->train();
  return v;
}

void write_model(const GrConvNet& net, const fs::path& path, nlohmann::json metadata) {
  write_model_file(path.string(), make_float_model_file(net->export_weights(), std::move(metadata)));
}

}  // namespace

void validate_train_options(const TrainOptions& o) {
  if (o.root.empty()) throw Error("train: no training data folder given");
  if (o.channels < 1 || o.channels > 256) throw Error("train: channel size C must be in [1, 256]");
  for (int size : {o.input_size, o.val_input_size > 0 ? o.val_input_size : o.input_size})
    if (size < 16 || size % 4 != 0 || size > 1024)
      throw Error("train: input sizes must be multiples of 4 in [16, 1024]");
  if (o.epochs < 1) throw Error("train: epochs must be >= 1");
  if (o.steps_per_epoch < 1) throw Error("train: steps per epoch must be >= 1");
  if (o.batch_size < 1 || o.batch_size > 256) throw Error("train: batch size must be in [1, 256]");
  if (!(o.learning_rate > 0 && o.learning_rate < 1)) throw Error("train: learning rate must be in (0, 1)");
  if (!(o.min_learning_rate > 0 && o.min_learning_rate <= o.learning_rate))
    throw Error("train: the minimum learning rate must be in (0, learning rate]");
  if (!(o.dropout >= 0 && o.dropout < 1)) throw Error("train: dropout must be in [0, 1)");
  if (!(o.width_norm > 0 && o.width_norm < 10000)) throw Error("train: width normalisation must be positive");
  if (!(o.zoom_min > 0 && o.zoom_min <= 1)) throw Error("train: minimum zoom must be in (0, 1]");
  if (o.threads < 1 || o.threads > 256) throw Error("train: threads must be in [1, 256]");
  if (o.resume && o.checkpoint_dir.empty()) throw Error("train: --resume needs a checkpoint folder");
  if (o.val_limit < 0) throw Error("train: validation limit must be >= 0");
}

double scheduled_learning_rate(const TrainOptions& o, int epoch, int step, int steps) {
  if (o.schedule == TrainOptions::Schedule::constant) return o.learning_rate;
  const double total = double(o.epochs) * steps;
  const double done = std::clamp((double(epoch - 1) * steps + (step - 1)) / std::max(1.0, total - 1), 0.0, 1.0);
  return o.min_learning_rate + 0.5 * (o.learning_rate - o.min_learning_rate) * (1 + std::cos(std::numbers::pi * done));
}

std::string format_progress(const TrainProgress& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "epoch %d/%d step %d/%d loss %.4f (pos %.4f cos %.4f sin %.4f width %.4f) %.2f s/step",
                p.epoch, p.epochs, p.step, p.steps, p.loss.total, p.loss.pos, p.loss.cos, p.loss.sin, p.loss.width,
                p.seconds_per_step);
  return buf;
}

TrainResult train_model(const TrainOptions& o, const ProgressSink& progress) {
  validate_train_options(o);
  const auto run_start = Clock::now();
  torch::set_num_threads(o.threads);

  const int val_size = o.val_input_size > 0 ? o.val_input_size : o.input_size;
  const GraspDataset train_set(o.dataset, o.root, o.input_size);
  // The validation images at their own crop size (the same sorted listing when they come from a split).
  const GraspDataset val_data(o.dataset, o.val_root.empty() ? o.root : o.val_root, val_size);
  std::vector<size_t> train_indices, val_indices;
  if (!o.val_root.empty()) {
    for (size_t i = 0; i < train_set.size(); ++i) train_indices.push_back(i);
    for (size_t i = 0; i < val_data.size(); ++i) val_indices.push_back(i);
  } else {
    const DatasetSplit split = make_split(train_set, o.split);
    train_indices = split.train;
    val_indices = split.test;
  }
  if (train_indices.empty()) throw Error("train: the training split is empty");
  if (o.val_limit > 0 && val_indices.size() > size_t(o.val_limit)) val_indices.resize(size_t(o.val_limit));

  const Architecture arch{o.channels, input_channels(o.mode), 4};
  torch::manual_seed(o.seed);
  GrConvNet net(arch, o.dropout);
  reference_init(*net);
  if (!o.init_model.empty()) net->import_weights(load_float_weights(o.init_model));
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(o.learning_rate));

  TrainResult result;
  result.train_images = int(train_indices.size());
  result.val_images = int(val_indices.size());
  double seconds_before = 0;  // training time of earlier runs of a resumed training
  int first_epoch = 1;
  const fs::path ckpt = o.checkpoint_dir;
  if (!o.checkpoint_dir.empty()) fs::create_directories(ckpt);
  if (o.resume) {
    const fs::path state_path = ckpt / "state.json";
    if (!fs::exists(state_path)) throw Error(state_path.string() + ": no checkpoint to resume from");
    nlohmann::json state;
    try {
      std::ifstream in(state_path);
      in >> state;
      if (state.at("architecture") != architecture_json(o))
        throw Error("checkpoint architecture " + state.at("architecture").dump() + " differs from the requested " +
                    architecture_json(o).dump());
      const int done = state.at("epoch").get<int>();
      torch::load(net, (ckpt / (epoch_stem(done) + ".pt")).string());
      torch::load(optimizer, (ckpt / (epoch_stem(done) + ".optim.pt")).string());
      for (const auto& r : state.at("history")) result.history.push_back(record_from_json(r));
      result.best_epoch = state.at("best_epoch").get<int>();
      result.best_success = state.at("best_success").get<double>();
      seconds_before = state.at("seconds_total").get<double>();
      first_epoch = done + 1;
    } catch (const nlohmann::json::exception& e) {
      throw Error(state_path.string() + ": bad checkpoint state (" + e.what() + ")");
    } catch (const c10::Error& e) {
      throw Error(ckpt.string() + ": cannot load the checkpoint (" + e.what_without_backtrace() + ")");
    }
  }

  BatchBuilder builder(train_set, o.mode, o.input_size, o.width_norm);
  const int batch = std::min<int>(o.batch_size, int(train_indices.size()));
  const int steps = std::max(1, std::min(o.steps_per_epoch, int(train_indices.size()) / batch));
  bool out_of_time = false;
  for (int epoch = first_epoch; epoch <= o.epochs && !out_of_time; ++epoch) {
    const auto epoch_start = Clock::now();
    torch::manual_seed(o.seed * 1000003ull + uint64_t(epoch));  // dropout masks: reproducible per epoch on resume
    synth::SceneRandom rng(o.seed, uint64_t(epoch));
    std::vector<size_t> order = train_indices;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[size_t(rng.integer(0, int(i) - 1))]);
    net->train();
    EpochRecord record;
    record.epoch = epoch;
    size_t cursor = 0;
    Batch b;
    for (int step = 1; step <= steps; ++step) {
      if (!builder.fill(order, cursor, batch, o.augment ? &rng : nullptr, o.zoom_min, b, result.skipped_images)) break;
      const double lr = scheduled_learning_rate(o, epoch, step, steps);
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      optimizer.zero_grad();
      const auto out = net->forward(b.x);
      const LossTerms loss = compute_loss(out, b);
      loss.total.backward();
      optimizer.step();
      StepLosses& m = record.train_loss;
      const double k = 1.0 / step;
      m.total += (loss.values.total - m.total) * k;
      m.pos += (loss.values.pos - m.pos) * k;
      m.cos += (loss.values.cos - m.cos) * k;
      m.sin += (loss.values.sin - m.sin) * k;
      m.width += (loss.values.width - m.width) * k;
      record.steps = step;
      if (progress) {
        TrainProgress p{epoch, o.epochs, step, steps, m, since(epoch_start) / step, nullptr, false};
        progress(p);
      }
      if (o.time_limit_s > 0 && since(run_start) > o.time_limit_s) {
        out_of_time = true;
        break;
      }
    }
    if (record.steps == 0) throw Error("train: no readable training example");

    const Validation v = validate(net, val_data, val_indices, o.mode, val_size, o.width_norm, std::max(1, o.batch_size),
                                  result.skipped_images);
    record.val_success = v.success;
    record.val_loss = v.loss;
    record.val_images = v.images;
    record.seconds = since(epoch_start);
    result.history.push_back(record);
    const bool best = record.val_success > result.best_success;
    if (best) {
      result.best_success = record.val_success;
      result.best_epoch = epoch;
    }
    if (!o.checkpoint_dir.empty()) {
      torch::save(net, (ckpt / (epoch_stem(epoch) + ".pt")).string());
      torch::save(optimizer, (ckpt / (epoch_stem(epoch) + ".optim.pt")).string());
      net->eval();
      write_model(net, ckpt / (epoch_stem(epoch) + ".grcv"),
                  {{"training", {{"epoch", epoch}, {"val_success", record.val_success}, {"options", options_json(o)}}},
                   {"decode", decode_json(o)}});
      net->train();
      nlohmann::json history = nlohmann::json::array();
      for (const auto& r : result.history) history.push_back(to_json(r));
      write_json_atomically(ckpt / "state.json", {{"epoch", epoch},
                                                  {"architecture", architecture_json(o)},
                                                  {"options", options_json(o)},
                                                  {"history", history},
                                                  {"best_epoch", result.best_epoch},
                                                  {"best_success", result.best_success},
                                                  {"seconds_total", seconds_before + since(run_start)}});
    }
    if (progress) {
      TrainProgress p{epoch,
                      o.epochs,
                      record.steps,
                      steps,
                      record.train_loss,
                      record.seconds / std::max(1, record.steps),
                      &result.history.back(),
                      best};
      progress(p);
    }
  }
  result.seconds = since(run_start);

  if (!o.out.empty()) {
    // The best validation epoch (the reference keeps the best-IoU checkpoint); without checkpoints, the last.
    if (!o.checkpoint_dir.empty() && result.best_epoch > 0 &&
        fs::exists(ckpt / (epoch_stem(result.best_epoch) + ".pt")))
      torch::load(net, (ckpt / (epoch_stem(result.best_epoch) + ".pt")).string());
    net->eval();
    nlohmann::json history = nlohmann::json::array();
    for (const auto& r : result.history) history.push_back(to_json(r));
    nlohmann::json meta = {{"training",
                            {{"trainer", "grconv train (LibTorch " TORCH_VERSION ")"},
                             {"options", options_json(o)},
                             {"best_epoch", result.best_epoch},
                             {"val_success", result.best_success},
                             {"val_images", result.val_images},
                             {"train_images", result.train_images},
                             {"data",
                              {{"train", dataset_record(train_set, train_indices)},
                               {"validation", dataset_record(val_data, val_indices)}}},
                             {"seconds_total", seconds_before + result.seconds},
                             {"history", history},
                             {"provenance", o.provenance}}},
                           {"decode", decode_json(o)}};
    const fs::path out_path = o.out;
    if (out_path.has_parent_path()) fs::create_directories(out_path.parent_path());
    write_model(net, out_path, std::move(meta));
  }
  return result;
}

}  // namespace grconv::train
