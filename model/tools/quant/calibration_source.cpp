#include "model/tools/quant/calibration_source.hpp"

#include <algorithm>
#include <filesystem>

#include "model/base/error.hpp"
#include "model/runtime/io/grasp_dataset.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv::quant {
namespace fs = std::filesystem;

const char* to_string(FrameSourceKind kind) {
  switch (kind) {
    case FrameSourceKind::npy: return "npy";
    case FrameSourceKind::cornell: return "cornell";
    case FrameSourceKind::jacquard: return "jacquard";
  }
  return "?";
}

namespace {

std::vector<size_t> evenly_spaced(size_t n, int max_frames) {
  std::vector<size_t> idx;
  if (max_frames <= 0 || size_t(max_frames) >= n) {
    for (size_t i = 0; i < n; ++i) idx.push_back(i);
  } else {
    for (int k = 0; k < max_frames; ++k) idx.push_back(size_t(double(k) * double(n) / max_frames));
  }
  return idx;
}

std::vector<std::string> list_npy(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".npy" || ext == ".npz")) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

FrameSource::FrameSource(const std::string& dir, const Architecture& arch, const std::string& kind_hint, int max_frames)
    : dir_(dir), arch_(arch) {
  if (!fs::is_directory(dir)) throw Error("calibration folder '" + dir + "' does not exist");
  if (kind_hint != "auto" && kind_hint != "npy" && kind_hint != "cornell" && kind_hint != "jacquard")
    throw Error("frame source kind '" + kind_hint + "' (auto, npy, cornell, jacquard)");
  std::vector<std::string> npy = kind_hint == "auto" || kind_hint == "npy" ? list_npy(dir) : std::vector<std::string>{};
  if (!npy.empty()) {
    kind_ = FrameSourceKind::npy;
    for (size_t i : evenly_spaced(npy.size(), max_frames)) {
      paths_.push_back(npy[i]);
      names_.push_back(fs::path(npy[i]).filename().string());
    }
    return;
  }
  if (kind_hint == "npy") throw Error("'" + dir + "' holds no .npy/.npz inputs");
  std::string problems;
  for (DatasetKind dk : {DatasetKind::cornell, DatasetKind::jacquard}) {
    if (kind_hint != "auto" && kind_hint != to_string(dk)) continue;
    try {
      dataset_ = std::make_unique<GraspDataset>(dk, dir);
    } catch (const Error& e) {
      problems += std::string(" ") + to_string(dk) + ": " + e.what() + ";";
      continue;
    }
    kind_ = dk == DatasetKind::cornell ? FrameSourceKind::cornell : FrameSourceKind::jacquard;
    for (size_t i : evenly_spaced(dataset_->size(), max_frames)) {
      dataset_index_.push_back(i);
      names_.push_back(dataset_->item(i).id);
    }
    return;
  }
  throw Error("'" + dir + "' holds no .npy/.npz inputs and no Cornell or Jacquard dataset:" + problems);
}

FrameSource::~FrameSource() = default;

Tensor FrameSource::load(size_t i) const {
  Tensor x;
  if (kind_ == FrameSourceKind::npy) {
    const std::string& path = paths_.at(i);
    if (path.ends_with(".npz")) {
      auto arrays = read_npz(path);
      auto it = arrays.find("x");
      if (it == arrays.end()) throw Error(path + ": .npz has no member 'x'");
      x = it->second.to_float();
    } else {
      const NpyArray a = read_npy(path);
      if (a.dtype != NpyDtype::f32) throw Error(path + ": input must be float32");
      x = a.to_float();
    }
    if (x.shape.size() == 4 && x.shape[0] == 1) x.shape.erase(x.shape.begin());
    if (x.shape.size() != 3 || x.shape[0] != arch_.input_channels)
      throw Error(path + ": shape " + shape_to_string(x.shape) + " is not [" + std::to_string(arch_.input_channels) +
                  ", H, W]");
    return x;
  }
  const Example ex = dataset_->load(dataset_index_.at(i));
  PreprocessOptions opt;
  opt.mode = input_mode_for_channels(arch_.input_channels);
  Preprocessor pre(opt);
  pre.run(ex.frame, ex.crop, x);
  return x;
}

}  // namespace grconv::quant
