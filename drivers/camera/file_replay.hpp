#pragma once
// Replays RGB + depth files at a set rate: a Cornell or Jacquard dataset folder (listed as the dataset
// evaluation lists it) or any folder of frame pairs (replay:DIR):
//   <stem>r.png + <stem>d.tiff            Cornell / `grconv synth` layout
//   <stem>_RGB.png + <stem>_perfect_depth.tiff   Jacquard layout
//   <stem>_rgb.png|_color.png + <stem>_depth.tiff|.png|.npy   generic (16-bit PNG depth × depth_scale)
// Depth in .tiff/.npy is float32 metres. Frames are sorted by path; the folder may hold intrinsics.json or
// camera.json (see intrinsics_lookup.hpp).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/intrinsics_lookup.hpp"

namespace grconv {
class GraspDataset;
}

namespace grconv::camera {

enum class ReplayKind { cornell, jacquard, files };

struct ReplayItem {
  std::string name, rgb_path, depth_path;
};

// The frame pairs of a replay:DIR folder (recursive, sorted). Throws grconv::Error when there are none.
std::vector<ReplayItem> list_frame_pairs(const std::string& folder);

// Depth image by extension: .tiff/.tif float32 m, .png 16-bit × depth_scale, .npy float32 m [H, W],
// .txt Cornell point cloud. Throws grconv::Error.
cv::Mat read_depth_file(const std::string& path, double depth_scale);

class FileReplaySource final : public FrameSource {
 public:
  FileReplaySource(ReplayKind kind, const std::string& folder, const SourceOptions& options);
  ~FileReplaySource() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  size_t size() const { return items_.size(); }
  const std::vector<ReplayItem>& items() const { return items_; }

 private:
  bool load(size_t index, Frame& frame, std::string& why);

  ReplayKind kind_;
  std::string folder_;
  std::unique_ptr<GraspDataset> dataset_;  // cornell / jacquard
  std::vector<ReplayItem> items_;
  IntrinsicsChoice intrinsics_;
  int expected_width_ = 0, expected_height_ = 0;  // from the intrinsics file, else the first good frame
  bool loop_;
  size_t index_ = 0;
};

}  // namespace grconv::camera
