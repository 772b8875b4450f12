#include "drivers/camera/file_replay.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "model/base/error.hpp"
#include "model/runtime/io/grasp_dataset.hpp"
#include "model/runtime/io/grasp_files.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv::camera {
namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) { return s.ends_with(suffix); }

struct PairRule {
  const char* rgb_suffix;
  std::vector<const char*> depth_suffixes;
};

const std::vector<PairRule>& pair_rules() {
  static const std::vector<PairRule> rules{
      {"_RGB.png", {"_perfect_depth.tiff", "_depth.tiff", "_depth.png", "_depth.npy"}},
      {"_rgb.png", {"_depth.tiff", "_depth.tif", "_depth.png", "_depth.npy"}},
      {"_color.png", {"_depth.tiff", "_depth.tif", "_depth.png", "_depth.npy"}},
      {"r.png", {"d.tiff", "d.tif"}},
  };
  return rules;
}

}  // namespace

std::vector<ReplayItem> list_frame_pairs(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error("replay folder " + folder + ": not a directory");
  std::vector<ReplayItem> items;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string path = it->path().string();
    for (const PairRule& rule : pair_rules()) {
      if (!ends_with(path, rule.rgb_suffix)) continue;
      const std::string stem = path.substr(0, path.size() - std::string(rule.rgb_suffix).size());
      for (const char* depth_suffix : rule.depth_suffixes) {
        if (fs::exists(stem + depth_suffix, ec)) {
          items.push_back({fs::path(stem).filename().string(), path, stem + depth_suffix});
          break;
        }
      }
      break;  // the first rule whose suffix matches owns the file
    }
  }
  if (ec) throw Error("replay folder " + folder + ": " + ec.message());
  std::sort(items.begin(), items.end(),
            [](const ReplayItem& a, const ReplayItem& b) { return a.rgb_path < b.rgb_path; });
  if (items.empty())
    throw Error("replay folder " + folder +
                ": no RGB + depth pairs (expected <stem>r.png + <stem>d.tiff, <stem>_RGB.png + "
                "<stem>_perfect_depth.tiff, or <stem>_rgb.png + <stem>_depth.tiff|.png|.npy)");
  return items;
}

cv::Mat read_depth_file(const std::string& path, double depth_scale) {
  if (ends_with(path, ".tiff") || ends_with(path, ".tif")) return read_depth_tiff(path);
  if (ends_with(path, ".txt")) return read_cornell_pcd_depth(path);
  if (ends_with(path, ".npy")) {
    const NpyArray a = read_npy(path);
    if (a.shape.size() != 2) throw Error(path + ": depth .npy must be [H, W]");
    if (a.dtype != NpyDtype::f32) throw Error(path + ": depth .npy must be float32 metres");
    cv::Mat depth(int(a.shape[0]), int(a.shape[1]), CV_32FC1);
    std::copy(a.bytes.begin(), a.bytes.end(), depth.data);
    return depth;
  }
  if (ends_with(path, ".png")) {
    const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (raw.empty()) throw Error(path + ": unreadable depth image");
    if (raw.type() != CV_16UC1) throw Error(path + ": depth PNG must be 16-bit single channel");
    cv::Mat depth;
    raw.convertTo(depth, CV_32F, depth_scale);
    return depth;
  }
  throw Error(path + ": unknown depth file type (expected .tiff, .png, .npy or .txt)");
}

FileReplaySource::FileReplaySource(ReplayKind kind, const std::string& folder, const SourceOptions& options)
    : FrameSource(options), kind_(kind), folder_(folder), loop_(options.loop.value_or(options.max_frames >= 0)) {
  if (kind == ReplayKind::files) {
    items_ = list_frame_pairs(folder);
  } else {
    dataset_ = std::make_unique<GraspDataset>(
        kind == ReplayKind::cornell ? DatasetKind::cornell : DatasetKind::jacquard, folder, options.crop_size);
    for (const DatasetItem& item : dataset_->items()) items_.push_back({item.id, item.rgb_path, item.depth_path});
  }
  const NominalCamera nominal = kind == ReplayKind::cornell    ? NominalCamera::kinect
                                : kind == ReplayKind::jacquard ? NominalCamera::jacquard
                                                               : NominalCamera::generic;
  intrinsics_ = find_intrinsics(options.intrinsics_path, folder, nominal);
  if (intrinsics_.known) {
    intrinsics_.known->validate();
    expected_width_ = intrinsics_.known->width;
    expected_height_ = intrinsics_.known->height;
  }
  options_.log(describe() + ": intrinsics from " + intrinsics_.origin);
}

FileReplaySource::~FileReplaySource() = default;

std::string FileReplaySource::describe() const {
  const char* kind = kind_ == ReplayKind::cornell ? "cornell" : kind_ == ReplayKind::jacquard ? "jacquard" : "replay";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g Hz", pacer_.rate_hz());
  return std::string(kind) + ":" + folder_ + " (" + std::to_string(items_.size()) + " frames, " + rate +
         (loop_ ? ", looping" : "") + ")";
}

bool FileReplaySource::load(size_t index, Frame& frame, std::string& why) {
  const ReplayItem& item = items_[index];
  std::optional<CropWindow> dataset_window;
  try {
    if (dataset_ && options_.crop == CropMode::dataset) {
      Example example = dataset_->load(index);
      frame.image = std::move(example.frame);
      dataset_window = example.crop;
    } else {
      frame.image.rgb = read_rgb_image(item.rgb_path);
      frame.image.depth = read_depth_file(item.depth_path, options_.depth_scale);
    }
  } catch (const Error& e) {
    why = e.what();
    return false;
  }
  why = frame_problem(frame.image, expected_width_, expected_height_, true, options_.crop_size);
  if (!why.empty()) return false;
  const int h = frame.image.rgb.rows, w = frame.image.rgb.cols;
  if (expected_width_ == 0) {  // the first good frame fixes the size of the stream
    expected_width_ = w;
    expected_height_ = h;
  }
  frame.intrinsics = intrinsics_.known ? *intrinsics_.known : nominal_intrinsics(intrinsics_.nominal, w, h);
  try {
    frame.crop = choose_crop(options_.crop, kind_ == ReplayKind::jacquard, h, w, options_.crop_size, dataset_window);
  } catch (const Error& e) {
    why = e.what();
    return false;
  }
  frame.name = item.name;
  return true;
}

bool FileReplaySource::next(Frame& frame) {
  for (;;) {
    if (limit_reached()) return false;
    if (index_ == items_.size()) {
      if (!loop_) return false;
      index_ = 0;
    }
    if (!pacer_.wait_next()) return false;
    const size_t index = index_++;
    std::string why;
    if (load(index, frame, why)) {
      deliver(frame);
      return true;
    }
    report_corrupt(items_[index].rgb_path, why);
    if (corrupt() >= items_.size() && delivered() == 0 && index_ == items_.size())
      throw Error(describe() + ": every frame is corrupt (last: " + why + ")");
  }
}

}  // namespace grconv::camera
