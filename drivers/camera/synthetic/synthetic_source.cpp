#include "drivers/camera/synthetic/synthetic_source.hpp"

#include <climits>
#include <cstdio>

#include "drivers/camera/intrinsics_lookup.hpp"
#include "model/base/error.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::camera {
namespace {

class SyntheticSource final : public FrameSource {
 public:
  SyntheticSource(uint64_t seed, const SourceOptions& options) : FrameSource(options), generator_(seed) {
    intrinsics_ = scene_camera_intrinsics(generator_.config().camera);
    intrinsics_.validate();
    if (options_.crop == CropMode::full) throw Error("synthetic source: crop 'full' needs square frames");
  }

  std::string describe() const override {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%g Hz", pacer_.rate_hz());
    return "synthetic:" + std::to_string(generator_.seed()) + " (" + std::to_string(intrinsics_.width) + "x" +
           std::to_string(intrinsics_.height) + ", " + rate + ")";
  }

  bool next(Frame& frame) override {
    for (;;) {
      if (limit_reached() || index_ == INT_MAX) return false;
      if (!pacer_.wait_next()) return false;
      const int index = index_++;
      std::string why;
      std::optional<CropWindow> dataset_window;
      try {
        generator_.render(index, frame.image, options_.crop == CropMode::dataset ? &grasps_ : nullptr);
        why = frame_problem(frame.image, intrinsics_.width, intrinsics_.height, true, options_.crop_size);
        if (why.empty() && options_.crop == CropMode::dataset && !grasps_.empty()) {
          double row = 0, col = 0;
          for (const synth::SceneGrasp& g : grasps_) {
            row += g.v;
            col += g.u;
          }
          dataset_window = crop_around(int(row / double(grasps_.size())), int(col / double(grasps_.size())),
                                       intrinsics_.height, intrinsics_.width, options_.crop_size);
        }
        if (why.empty())
          frame.crop = choose_crop(options_.crop, false, intrinsics_.height, intrinsics_.width, options_.crop_size,
                                   dataset_window);
      } catch (const Error& e) {
        why = e.what();
      }
      if (!why.empty()) {
        report_corrupt("synthetic scene " + std::to_string(index), why);
        continue;
      }
      frame.intrinsics = intrinsics_;
      frame.name = "scene" + std::to_string(index);
      deliver(frame);
      return true;
    }
  }

 private:
  synth::SceneGenerator generator_;
  calib::CameraIntrinsics intrinsics_;
  std::vector<synth::SceneGrasp> grasps_;
  int index_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> make_synthetic_source(uint64_t seed, const SourceOptions& options) {
  return std::make_unique<SyntheticSource>(seed, options);
}

}  // namespace grconv::camera
